# pkm_references: joint references from Cartesian trajectories and the pre-motion feasibility
# check (robot model × trajectory). Pure: Eigen only.
add_library(pkm_references src/joint_reference.cc)
target_include_directories(pkm_references PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(pkm_references PUBLIC pkm_robots pkm_trajectory PRIVATE $<BUILD_INTERFACE:pkm_warnings>)
install(TARGETS pkm_references EXPORT pkm_cellTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

if(PKM_BUILD_TESTS)
  add_executable(references_test test/feasibility_test.cc)
  target_link_libraries(references_test PRIVATE pkm_references GTest::gtest_main $<BUILD_INTERFACE:pkm_warnings>)
  gtest_discover_tests(references_test)
endif()
