# pkm_supervisor_stop: the supervisor's controlled stops (IEC 60204-1 categories 1 and 2), a
# bounded-jerk stop profile tracked by a law from the controllers registry. Pure: no DDS, no I/O;
# start()/step() allocate nothing.
pkm_add_library(pkm_supervisor_stop
  SOURCES src/controlled_stop.cc
  PUBLIC_DEPS pkm_controllers pkm_supervisor_limits)

if(PKM_BUILD_TESTS)
  # The test executable as pkm_add_library(... TEST ...) would declare it, plus: the closed-loop
  # tests drive the simulated plant (pkm_sim) of the scenario files (pkm_scenarios), which the
  # library itself depends on neither; and the ctest names get the prefix "stop." so that
  # `ctest -R stop` selects them (ctest matches case-sensitively; the gtest suites are CamelCase).
  add_executable(controlled_stop_test test/controlled_stop_test.cc)
  target_link_libraries(controlled_stop_test PRIVATE pkm_supervisor_stop pkm_testing
                        pkm_test_main pkm_sim pkm_scenarios $<BUILD_INTERFACE:pkm_warnings>)
  target_compile_definitions(controlled_stop_test PRIVATE
    PKM_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios/files"
    PKM_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/scenarios/test/data")
  gtest_discover_tests(controlled_stop_test TEST_PREFIX "stop." DISCOVERY_TIMEOUT 30)
endif()
