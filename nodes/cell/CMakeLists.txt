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
  # Process-level tests: every node a real process on a private domain, loopback only.
  foreach(t cell_test supervisor_test supervisor_realtime_test)
    add_executable(${t} test/${t}.cc)
    target_link_libraries(${t} PRIVATE pkm_scenarios pkm_recording pkm_runtime GTest::gtest_main
                          $<BUILD_INTERFACE:pkm_warnings>)
    target_compile_definitions(${t} PRIVATE
      PKM_CELL_BIN_DIR="${CMAKE_CURRENT_BINARY_DIR}"
      PKM_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/scenarios/test/data")
    add_dependencies(${t} plant_server trajectory controller supervisor logger)
    target_include_directories(${t} PRIVATE ${PROJECT_SOURCE_DIR}/nodes/runtime/test)
    # Every process-level test runs on both DDS backends: as is (Fast DDS) and as NAME/cyclone.
    set(_serial OFF)
    if(t STREQUAL supervisor_realtime_test)  # real deadlines: nothing else on the CPUs
      set(_serial ON)
    endif()
    gtest_discover_tests(${t} DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300 RUN_SERIAL ${_serial})
    gtest_discover_tests(${t} DISCOVERY_TIMEOUT 30 TEST_SUFFIX /cyclone
      PROPERTIES TIMEOUT 300 RUN_SERIAL ${_serial} ENVIRONMENT PKM_DDS_BACKEND=cyclone)
  endforeach()
  target_link_libraries(supervisor_test PRIVATE pkm_supervisor_stop)
  foreach(t supervisor_test supervisor_realtime_test)
    target_compile_definitions(${t} PRIVATE PKMCTL="$<TARGET_FILE:pkmctl>")
    add_dependencies(${t} pkmctl)
  endforeach()
  # Unit tests of the nodes' pure parts (no DDS participant).
  foreach(t fault_injector_test drive_guard_test)
    add_executable(${t} test/${t}.cc)
    target_link_libraries(${t} PRIVATE pkm_cell_node pkm_testing GTest::gtest_main
                          $<BUILD_INTERFACE:pkm_warnings>)
    gtest_discover_tests(${t} DISCOVERY_TIMEOUT 30)
  endforeach()
  # A node started with the wrong name or kind says what the graph has.
  set(graph ${PROJECT_SOURCE_DIR}/scenarios/test/data/small_delta_cell.pbtxt)
  add_test(NAME cell.unknown_node_name COMMAND controller --graph ${graph} --node ctrl.dcal)
  set_tests_properties(cell.unknown_node_name PROPERTIES
    PASS_REGULAR_EXPRESSION "no node 'ctrl.dcal' in the graph; expected one of: trajectory, ctrl.ct, supervisor, logger, plant")
  add_test(NAME cell.wrong_node_kind COMMAND supervisor --graph ${graph} --node plant)
  set_tests_properties(cell.wrong_node_kind PROPERTIES
    PASS_REGULAR_EXPRESSION "node 'plant' is a plant_server, not a supervisor")
  add_test(NAME cell.malformed_graph COMMAND plant_server
    --graph ${PROJECT_SOURCE_DIR}/scenarios/test/data/bad_graph_effort_size.pbtxt)
  set_tests_properties(cell.malformed_graph PROPERTIES
    PASS_REGULAR_EXPRESSION "bad_graph_effort_size.pbtxt:3:[0-9]+: expected 1 value or 3")
endif()
