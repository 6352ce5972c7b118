# What a test binary leaves: nothing when it passed; its files, in one pkm-test-* folder, when it
# failed. Run as: cmake -DPROBE=<scratch_probe> -DROOT=<empty folder> -P scratch_folder_check.cmake
file(REMOVE_RECURSE ${ROOT})
file(MAKE_DIRECTORY ${ROOT})
execute_process(COMMAND ${CMAKE_COMMAND} -E env TEST_TMPDIR=${ROOT} ${PROBE} RESULT_VARIABLE rc
                OUTPUT_QUIET)
file(GLOB left ${ROOT}/*)
if(NOT rc EQUAL 0 OR left)
  message(FATAL_ERROR "a passing test binary exited ${rc} and left: ${left}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E env TEST_TMPDIR=${ROOT} PKM_SCRATCH_PROBE_FAIL=1
                ${PROBE} RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
file(GLOB kept ${ROOT}/pkm-test-*/written_by_test ${ROOT}/pkm-test-*/written_by_child)
list(LENGTH kept n)
if(rc EQUAL 0 OR NOT n EQUAL 2 OR NOT err MATCHES "test files kept in ${ROOT}/pkm-test-")
  message(FATAL_ERROR "a failing test binary exited ${rc}, kept ${kept}, said: ${err}")
endif()
file(REMOVE_RECURSE ${ROOT})
