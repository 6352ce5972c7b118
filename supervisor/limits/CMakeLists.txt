# pkm_supervisor_limits: the safety supervisor's per-cycle limit checks with typed verdicts.
# Pure: robots only, no DDS, no I/O, no allocation on the real-time path.
pkm_add_library(pkm_supervisor_limits
  SOURCES src/limits.cc
  PUBLIC_DEPS pkm_robots
  TEST test/limits_test.cc test/limits_fuzz_test.cc)

if(PKM_BUILD_TESTS)
  # The fuzz test counts allocations through pkm_testing's malloc replacement.
  target_compile_definitions(limits_fuzz_test PRIVATE PKM_COUNT_ALLOCATIONS=1)

  # The same fuzz test under AddressSanitizer + UndefinedBehaviorSanitizer. The sanitizers must
  # instrument the code under test, so the executable compiles limits.cc and pkm_robots' sources
  # itself (read from the target, not listed twice) instead of linking the uninstrumented
  # libraries. pkm_testing is left out: its malloc replacement would fight ASan's allocator, so
  # the allocation assertions are compiled out (no PKM_COUNT_ALLOCATIONS).
  set(pkm_sanitize -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  get_target_property(robots_dir pkm_robots SOURCE_DIR)
  get_target_property(robots_sources pkm_robots SOURCES)
  list(TRANSFORM robots_sources PREPEND "${robots_dir}/")
  # The shipped robots by name (pkm_robot_description), instrumented the same way; its one
  # generated source is already absolute.
  get_target_property(description_dir pkm_robot_description SOURCE_DIR)
  get_target_property(description_sources pkm_robot_description SOURCES)
  foreach(source ${description_sources})
    if(IS_ABSOLUTE ${source})
      list(APPEND robots_sources ${source})
    else()
      list(APPEND robots_sources ${description_dir}/${source})
    endif()
  endforeach()
  add_executable(limits_fuzz_asan_test test/limits_fuzz_test.cc src/limits.cc ${robots_sources})
  target_include_directories(limits_fuzz_asan_test PRIVATE
    ${CMAKE_CURRENT_SOURCE_DIR}/include
    $<TARGET_PROPERTY:pkm_robots,INTERFACE_INCLUDE_DIRECTORIES>
    $<TARGET_PROPERTY:pkm_robot_description,INCLUDE_DIRECTORIES>)
  target_compile_options(limits_fuzz_asan_test PRIVATE ${pkm_sanitize})
  target_link_options(limits_fuzz_asan_test PRIVATE ${pkm_sanitize})
  target_link_libraries(limits_fuzz_asan_test PRIVATE pkm_types pkm_test_main pkm_config_proto
                        pkm_config_loader
                        $<BUILD_INTERFACE:pkm_warnings>)
  # Its own prefix: the same test names as limits_fuzz_test, and ctest names must be unique.
  gtest_discover_tests(limits_fuzz_asan_test TEST_PREFIX "asan." DISCOVERY_TIMEOUT 60)
endif()
