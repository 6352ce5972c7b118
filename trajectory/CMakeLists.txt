# pkm_trajectory — the reference trajectories of spec §5 (quintic way-point sequences, the
# Delta pick-and-place, repetition). A pure library: C++ and Eigen only, no DDS, no I/O, and
# Trajectory::sample() allocates nothing.
add_library(pkm_trajectory
  src/builtin.cc
  src/pick_and_place.cc
  src/quintic_sequence.cc
  src/repeated.cc
  src/trajectory.cc)
target_include_directories(pkm_trajectory
  PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>
  PRIVATE
    src)
target_link_libraries(pkm_trajectory
  PUBLIC pkm_types Eigen3::Eigen
  # BUILD_INTERFACE: a static library's private dependencies are still exported (as LINK_ONLY),
  # and pkm_warnings is a build-only flag set that has no business in the install export.
  PRIVATE $<BUILD_INTERFACE:pkm_warnings>)

install(TARGETS pkm_trajectory
  EXPORT pkm_cellTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION include)

if(PKM_BUILD_TESTS)
  add_executable(trajectory_test test/trajectory_test.cc)
  target_link_libraries(trajectory_test PRIVATE pkm_trajectory GTest::gtest_main pkm_warnings)
  gtest_discover_tests(trajectory_test)
endif()
