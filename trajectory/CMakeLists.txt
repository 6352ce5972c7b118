# pkm_trajectory — the reference trajectories of spec §5 (quintic way-point sequences, the
# Delta pick-and-place, repetition). A pure library: C++ and Eigen only, no DDS, no I/O, and
# Trajectory::sample() allocates nothing.
pkm_add_library(pkm_trajectory
  SOURCES src/builtin.cc src/pick_and_place.cc src/quintic_sequence.cc src/repeated.cc
          src/retimed_reference.cc src/trajectory.cc src/goal_path.cc src/hold.cc
  PUBLIC_DEPS pkm_types Eigen3::Eigen
  TEST test/trajectory_test.cc test/retimed_reference_test.cc test/goal_path_test.cc)
target_include_directories(pkm_trajectory PRIVATE src)
