# pkm_robots: kinematics and dynamics of the four PKMs. Pure: Eigen only, no DDS, no I/O.
pkm_add_library(pkm_robots
  SOURCES src/parallel_robot.cc src/plant_dynamics.cc src/robot_description.cc
  PUBLIC_DEPS pkm_types Eigen3::Eigen
  TEST test/robots_test.cc)
add_subdirectory(description)
