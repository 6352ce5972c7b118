# pkm_scenarios: the configuration loader (protobuf text, file:line:column errors) and the
# thesis experiments as scenario files run through the in-process closed loop.
pkm_add_library(pkm_scenarios
  SOURCES src/scenario.cc src/graph.cc
  PUBLIC_DEPS pkm_sim pkm_config_proto pkm_config_loader pkm_robot_description pkm_supervisor_limits
  TEST test/scenario_test.cc test/graph_test.cc)
target_link_libraries(pkm_scenarios PRIVATE pkm_layout)  # the shipped scenarios
install(DIRECTORY files/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pkm_cell/scenarios/files
  COMPONENT runtime)
if(PKM_BUILD_TESTS)
  foreach(t scenario_test graph_test)
    target_compile_definitions(${t} PRIVATE
      PKM_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/files"
      PKM_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/test/data")
  endforeach()
endif()
