# The cell's processes: thin shells around sim::ControllerSide and the runtime (the supervisor's
# is built from supervisor/node, the plant's from plant_server/, both into this binary dir).
add_library(pkm_cell_node STATIC cell_node.cc event_queue.cc fault_injector.cc controller_cycle.cc
                                 controller_session.cc setpoint_stream.cc trajectory_stream.cc
                                 goal_desk.cc redelivery_filter.cc)
target_include_directories(pkm_cell_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pkm_cell_node PUBLIC pkm_runtime pkm_scenarios pkm_deploy pkm_motions
                      pkm_layout spdlog::spdlog
                      PRIVATE $<BUILD_INTERFACE:pkm_warnings>)
# The node kinds of this folder as components (component.h): run alone by their executables,
# or several in one process by nodes/host's pkm-process.
add_library(pkm_cell_components STATIC trajectory_component.cc controller_component.cc
                                       logger_component.cc recorder.cc)
target_link_libraries(pkm_cell_components PUBLIC pkm_cell_node PRIVATE pkm_recording
                      $<BUILD_INTERFACE:pkm_warnings>)
foreach(node trajectory controller logger)
  pkm_add_node_program(${node} pkm-${node} SOURCES ${node}_main.cc LIBS pkm_cell_components)
endforeach()

if(PKM_BUILD_TESTS)
  # Unit tests of the nodes' pure parts (no DDS participant). The process-level tests: tests/.
  foreach(t event_queue_test fault_injector_test controller_cycle_test controller_session_test
            setpoint_stream_test trajectory_stream_test goal_desk_test redelivery_filter_test)
    add_executable(${t} test/${t}.cc)
    target_link_libraries(${t} PRIVATE pkm_cell_node pkm_testing pkm_test_main
                          $<BUILD_INTERFACE:pkm_warnings>)
    gtest_discover_tests(${t} DISCOVERY_TIMEOUT 30)
  endforeach()
  # A node in this process with its real participant on loopback: its per-cycle calls.
  add_executable(cell_node_test test/cell_node_test.cc)
  target_link_libraries(cell_node_test PRIVATE pkm_cell_node pkm_testing pkm_test_main
                        $<BUILD_INTERFACE:pkm_warnings>)
  target_compile_definitions(cell_node_test PRIVATE PKM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(cell_node_test DISCOVERY_TIMEOUT 30)
  # The recorder with real participants on loopback (one process, both vendors).
  add_executable(recorder_test test/recorder_test.cc)
  target_link_libraries(recorder_test PRIVATE pkm_cell_components pkm_recording pkm_test_main
                        $<BUILD_INTERFACE:pkm_warnings>)
  gtest_discover_tests(recorder_test DISCOVERY_TIMEOUT 30)
endif()
