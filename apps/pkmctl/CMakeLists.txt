add_executable(pkmctl main.cc robots_command.cc sim_command.cc launch_command.cc
  operator_command.cc deploy_command.cc cell_target.cc inspect_command.cc monitor_command.cc
  security_command.cc launch_report.cc run_folder.cc move_command.cc recording_command.cc)
target_link_libraries(pkmctl PRIVATE pkm_scenarios pkm_runtime pkm_client pkm_deploy pkm_recording pkm_report pkm_layout
                      pkm_plant_loop
                      nlohmann_json::nlohmann_json $<BUILD_INTERFACE:pkm_warnings>)
add_dependencies(pkmctl plant_server trajectory controller supervisor logger pkm_process)
install(TARGETS pkmctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)

if(PKM_BUILD_TESTS)
  # The launch's report, pure (typed messages in, JSON and text out).
  add_executable(launch_report_test test/launch_report_test.cc launch_report.cc)
  target_include_directories(launch_report_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(launch_report_test PRIVATE pkm_msgs nlohmann_json::nlohmann_json
                        pkm_test_main $<BUILD_INTERFACE:pkm_warnings>)
  gtest_discover_tests(launch_report_test DISCOVERY_TIMEOUT 30)
  add_executable(run_folder_test test/run_folder_test.cc run_folder.cc)
  target_include_directories(run_folder_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(run_folder_test PRIVATE pkm_test_main $<BUILD_INTERFACE:pkm_warnings>)
  gtest_discover_tests(run_folder_test DISCOVERY_TIMEOUT 30)
  # The command line, end to end (each checks output that could be wrong).
  set(data ${PROJECT_SOURCE_DIR}/scenarios/test/data)
  add_test(NAME pkmctl.every_command_has_help
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/help_test.sh $<TARGET_FILE:pkmctl>)
  add_test(NAME pkmctl.sim_json COMMAND pkmctl sim ${data}/small_delta.pbtxt --json)
  set_tests_properties(pkmctl.sim_json PROPERTIES
    PASS_REGULAR_EXPRESSION "\"label\": \"ARISE\".*\"improvement_pct\": \\{\"translation\": [0-9]")
  add_test(NAME pkmctl.sim_malformed_file COMMAND pkmctl sim ${data}/syntax_error.pbtxt)
  set_tests_properties(pkmctl.sim_malformed_file PROPERTIES WILL_FAIL ON)
  add_test(NAME pkmctl.sim_malformed_file_location COMMAND pkmctl sim ${data}/syntax_error.pbtxt)
  set_tests_properties(pkmctl.sim_malformed_file_location PROPERTIES
    PASS_REGULAR_EXPRESSION "syntax_error.pbtxt:6:[0-9]+: ")
  add_test(NAME pkmctl.sim_unknown_law COMMAND pkmctl sim --robot delta --law pid)
  set_tests_properties(pkmctl.sim_unknown_law PROPERTIES
    PASS_REGULAR_EXPRESSION "unknown law 'pid'; expected one of: pd, .*adaptive_rise, l1")
  add_test(NAME pkmctl.sim_list COMMAND pkmctl sim --list)
  set_tests_properties(pkmctl.sim_list PROPERTIES
    PASS_REGULAR_EXPRESSION "exp9_arrow_l1_vs_l1_adaptive_ff.*laws: pd ")
  add_test(NAME pkmctl.launch_malformed_graph COMMAND pkmctl launch ${data}/bad_graph_syntax.pbtxt)
  set_tests_properties(pkmctl.launch_malformed_graph PROPERTIES
    PASS_REGULAR_EXPRESSION "bad_graph_syntax.pbtxt:2:7: Unknown enumeration value of \"SOMETIMES\"")
  add_test(NAME pkmctl.launch_bad_check_name COMMAND pkmctl launch ${data}/bad_graph_check.pbtxt)
  set_tests_properties(pkmctl.launch_bad_check_name PROPERTIES
    PASS_REGULAR_EXPRESSION "bad_graph_check.pbtxt:3:[0-9]+: unknown check 'torque_limit'; expected one of: wrong_size, non_finite, stale_seq")
  add_test(NAME pkmctl.stop_bad_category COMMAND pkmctl stop --category 3 --domain 231)
  set_tests_properties(pkmctl.stop_bad_category PROPERTIES
    PASS_REGULAR_EXPRESSION "--category must be 0, 1 or 2, not '3'")
  add_test(NAME pkmctl.status_no_cell COMMAND pkmctl status --domain 231 --prefix nobody/)
  set_tests_properties(pkmctl.status_no_cell PROPERTIES
    PASS_REGULAR_EXPRESSION "no node reports on domain 231 with prefix 'nobody/'")
  # The shipped three-host graph deploys: one bundle per host, each host's nodes named.
  add_test(NAME pkmctl.deploy_three_hosts COMMAND pkmctl deploy
    ${PROJECT_SOURCE_DIR}/deploy/graphs/exp6_delta_three_hosts.pbtxt --out ${CMAKE_CURRENT_BINARY_DIR}/deploy_out)
  set_tests_properties(pkmctl.deploy_three_hosts PROPERTIES PASS_REGULAR_EXPRESSION
    "exp6_delta_three_hosts: 3 hosts, the units start /usr/bin \\(Debian package pkm-cell [0-9.]+\\)\n  a +10.77.0.1 +plant supervisor\n.*install.sh, then systemctl start pkm-exp6_delta_three_hosts-a.target.*  b +10.77.0.2 +ctrl.arise\n.*  c +10.77.0.3 +trajectory logger")
  add_test(NAME pkmctl.deploy_needs_hosts COMMAND pkmctl deploy ${data}/small_delta_cell.pbtxt --out ${CMAKE_CURRENT_BINARY_DIR}/deploy_none)
  set_tests_properties(pkmctl.deploy_needs_hosts PROPERTIES
    PASS_REGULAR_EXPRESSION "no host sections: a deployment needs to know which machine runs which node")
  add_test(NAME pkmctl.robots_json COMMAND pkmctl robots --json)
  set_tests_properties(pkmctl.robots_json PROPERTIES PASS_REGULAR_EXPRESSION "\"all_feasible\": true")
endif()
