# pkm_supervisor_core: the supervisor as a pure state machine (SupervisorCore: modes, arbitration
# among controllers, watchdog in plant cycles, hand-over, stop categories, reset policy, events)
# and which rejections become events (RejectionSummary). No DDS, no I/O, no allocation on the
# real-time path: fed plain messages, unit-tested and fuzzed directly.
pkm_add_library(pkm_supervisor_core
  SOURCES src/core_types.cc src/event_raiser.cc src/plant_states.cc src/rejection_recorder.cc
          src/resumption.cc src/controller_watchdog.cc src/controller_set.cc
          src/drive_commands.cc src/stop_machine.cc src/effort_arbiter.cc src/writer_gate.cc
          src/saturation_watch.cc src/rejection_summary.cc src/supervisor_core.cc
  PUBLIC_DEPS pkm_supervisor_limits pkm_supervisor_stop pkm_controllers pkm_sim pkm_msgs
  TEST test/rejection_summary_test.cc test/supervisor_core_test.cc test/silence_histogram_test.cc
       test/supervisor_parts_test.cc
       test/writer_binding_test.cc
       test/supervisor_core_fuzz_test.cc)

if(PKM_BUILD_TESTS)
  # The fuzz counts the real-time calls' allocations through pkm_testing's malloc replacement.
  target_compile_definitions(supervisor_core_fuzz_test PRIVATE PKM_COUNT_ALLOCATIONS=1)
  target_include_directories(supervisor_core_test PRIVATE test)
  target_include_directories(supervisor_parts_test PRIVATE test)

  # The same fuzz under AddressSanitizer + UndefinedBehaviorSanitizer, the supervisor's own code
  # instrumented (the core, the limit checks, the controlled stop: compiled into the executable
  # from their targets' sources); the models and laws they call are linked as built (ASan and
  # UBSan accept uninstrumented callees). No allocation counting: its malloc replacement would
  # fight ASan's allocator.
  set(pkm_sanitize -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  set(instrumented)
  foreach(lib pkm_supervisor_core pkm_supervisor_limits pkm_supervisor_stop)
    get_target_property(dir ${lib} SOURCE_DIR)
    get_target_property(sources ${lib} SOURCES)
    list(TRANSFORM sources PREPEND "${dir}/")
    list(APPEND instrumented ${sources})
  endforeach()
  add_executable(supervisor_core_fuzz_asan_test test/supervisor_core_fuzz_test.cc ${instrumented})
  target_include_directories(supervisor_core_fuzz_asan_test PRIVATE
    $<TARGET_PROPERTY:pkm_supervisor_core,INTERFACE_INCLUDE_DIRECTORIES>
    $<TARGET_PROPERTY:pkm_supervisor_limits,INTERFACE_INCLUDE_DIRECTORIES>
    $<TARGET_PROPERTY:pkm_supervisor_stop,INTERFACE_INCLUDE_DIRECTORIES>)
  target_compile_options(supervisor_core_fuzz_asan_test PRIVATE ${pkm_sanitize})
  target_link_options(supervisor_core_fuzz_asan_test PRIVATE ${pkm_sanitize})
  target_link_libraries(supervisor_core_fuzz_asan_test PRIVATE pkm_controllers pkm_robot_description pkm_msgs
                        pkm_test_main $<BUILD_INTERFACE:pkm_warnings>)
  gtest_discover_tests(supervisor_core_fuzz_asan_test TEST_PREFIX "asan." DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 900)
endif()

if(PKM_BUILD_TESTS)
  # What adding a supervisor check takes: the table of checks and the checker built with one more
  # check (PKM_TEST_ONLY_CHECK), and the supervisor's default reactions that follow from it.
  get_target_property(limits_dir pkm_supervisor_limits SOURCE_DIR)
  add_executable(test_only_check_test test/test_only_check_test.cc ${limits_dir}/src/limits.cc
                                      src/core_types.cc)
  target_compile_definitions(test_only_check_test PRIVATE PKM_TEST_ONLY_CHECK=1)
  target_include_directories(test_only_check_test PRIVATE
    $<TARGET_PROPERTY:pkm_supervisor_core,INTERFACE_INCLUDE_DIRECTORIES>
    $<TARGET_PROPERTY:pkm_supervisor_limits,INTERFACE_INCLUDE_DIRECTORIES>
    $<TARGET_PROPERTY:pkm_supervisor_stop,INTERFACE_INCLUDE_DIRECTORIES>)
  target_link_libraries(test_only_check_test PRIVATE pkm_robot_description pkm_controllers pkm_msgs
                        pkm_test_main $<BUILD_INTERFACE:pkm_warnings>)
  gtest_discover_tests(test_only_check_test DISCOVERY_TIMEOUT 30)
endif()
