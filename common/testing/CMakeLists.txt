# pkm_testing: helpers for the test suites only (never linked into a product binary).
add_library(pkm_testing STATIC src/allocation_counter.cc)
target_include_directories(pkm_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Tests name the shipped robots ("delta", …): every test binary can load them.
target_link_libraries(pkm_testing PUBLIC pkm_robot_description PRIVATE $<BUILD_INTERFACE:pkm_warnings>)

# pkm_test_main: the main of every test binary (GoogleTest's, in a private scratch folder that
# is removed when the run passed; a hung test's report). Link it instead of GTest::gtest_main.
add_library(pkm_test_main STATIC src/test_main.cc src/hang_report.cc)
target_link_libraries(pkm_test_main PUBLIC GTest::gtest PRIVATE $<BUILD_INTERFACE:pkm_warnings>)

add_executable(scratch_probe test/scratch_probe.cc)
target_link_libraries(scratch_probe PRIVATE pkm_test_main $<BUILD_INTERFACE:pkm_warnings>)
add_test(NAME testing.scratch_folder_removed_when_passed_kept_when_failed
         COMMAND ${CMAKE_COMMAND} -DPROBE=$<TARGET_FILE:scratch_probe>
                 -DROOT=${CMAKE_CURRENT_BINARY_DIR}/scratch_check -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/test/scratch_folder_check.cmake)

add_executable(hang_probe test/hang_probe.cc)
target_link_libraries(hang_probe PRIVATE pkm_test_main $<BUILD_INTERFACE:pkm_warnings>)
add_test(NAME testing.a_hung_test_says_where_it_waits_and_fails
         COMMAND ${CMAKE_COMMAND} -DPROBE=$<TARGET_FILE:hang_probe> -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/test/hang_report_check.cmake)
