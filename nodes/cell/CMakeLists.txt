# The cell's processes: thin shells around sim::PlantSide / ControllerSide and the runtime.
add_library(pkm_cell_node STATIC cell_node.cc drive_guard.cc fault_injector.cc)
target_include_directories(pkm_cell_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pkm_cell_node PUBLIC pkm_runtime pkm_scenarios spdlog::spdlog
                      PRIVATE $<BUILD_INTERFACE:pkm_warnings>)
foreach(node plant_server trajectory controller logger)
  add_executable(${node} ${node}_main.cc)
  target_link_libraries(${node} PRIVATE pkm_cell_node pkm_recording $<BUILD_INTERFACE:pkm_warnings>)
  install(TARGETS ${node} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()

if(PKM_BUILD_TESTS)
  # Unit tests of the nodes' pure parts (no DDS participant). The process-level tests: tests/.
  foreach(t fault_injector_test drive_guard_test)
    add_executable(${t} test/${t}.cc)
    target_link_libraries(${t} PRIVATE pkm_cell_node pkm_testing GTest::gtest_main
                          $<BUILD_INTERFACE:pkm_warnings>)
    gtest_discover_tests(${t} DISCOVERY_TIMEOUT 30)
  endforeach()
endif()
