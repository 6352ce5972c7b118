add_library(pkm_robots
  src/parallel_robot.cc
  src/plant_dynamics.cc
  src/catalogue.cc)
add_library(pkm::robots ALIAS pkm_robots)
target_include_directories(pkm_robots PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(pkm_robots PUBLIC pkm_types Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:pkm_warnings>)
install(TARGETS pkm_robots EXPORT pkm_cellTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

if(PKM_BUILD_TESTS)
  add_executable(robots_test test/robots_test.cc)
  target_link_libraries(robots_test PRIVATE pkm_robots GTest::gtest_main pkm_warnings)
  gtest_discover_tests(robots_test)
endif()
