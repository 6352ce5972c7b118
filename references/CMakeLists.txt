# pkm_references: joint references from Cartesian trajectories and the pre-motion feasibility
# check (robot model × trajectory). Pure: Eigen only.
pkm_add_library(pkm_references
  SOURCES src/joint_reference.cc
  PUBLIC_DEPS pkm_robots pkm_trajectory
  TEST test/feasibility_test.cc)
