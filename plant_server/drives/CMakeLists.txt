# pkm_plant_drives: the drive-bridge seam (DriveBridge), the drives' own watchdog and latched
# fault (DriveGuard) and the simulated drive set behind the seam (SimulatedDrives, around
# sim::PlantSide). Pure: no DDS, no I/O, no allocation per cycle.
pkm_add_library(pkm_plant_drives
  SOURCES src/drive_guard.cc src/simulated_drives.cc
  PUBLIC_DEPS pkm_scenarios
  TEST test/drive_guard_test.cc test/simulated_drives_test.cc)
