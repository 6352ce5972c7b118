# pkm_plant_loop: the plant loop's parts that are not drives and not messages: its pace
# (LoopPacing, clock injected), one run's scoring and record (PlantRun, CycleRecord) and its
# JSON result line.
pkm_add_library(pkm_plant_loop
  SOURCES src/loop_pacing.cc src/cycle_record.cc src/plant_run.cc src/latency_histogram.cc
  PUBLIC_DEPS pkm_plant_drives
  TEST test/loop_pacing_test.cc test/plant_run_test.cc test/latency_histogram_test.cc)
