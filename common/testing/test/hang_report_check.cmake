# A hung test binary (hang_probe) under the watchdog: fails within its seconds, says which test
# hung, prints the threads of the test and of the process it started (scheduling, CPU use, where
# they wait) and their stacks, has
# what the test printed before the hang in its output, and leaves no process behind.
# Run as: cmake -DPROBE=<hang_probe> -P hang_report_check.cmake
string(TIMESTAMP started "%s")
execute_process(COMMAND ${CMAKE_COMMAND} -E env PKM_TEST_WATCHDOG_S=2 ${PROBE}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 120)
string(TIMESTAMP ended "%s")
math(EXPR took "${ended} - ${started}")
string(REGEX MATCH "started child ([0-9]+)" _ "${out}")
set(child ${CMAKE_MATCH_1})
set(problems "")
if(rc EQUAL 0 OR NOT rc MATCHES "^[0-9]+$")
  string(APPEND problems "exit ${rc}, expected a failure; ")
endif()
if(NOT child)
  string(APPEND problems "what the test printed before the hang is missing; ")
endif()
foreach(expected "HangProbe.WaitsForAChildThatNeverEnds still running after 2 s"
                 "process ${child}: sleep 3600"
                 "thread [0-9]+ +hang_probe +state [A-Z] (OTHER|FIFO|RR) [0-9]+ CPU [0-9]+ +[0-9]+ %"
                 "set to SCHED_OTHER" "stacks of process ${child}"
                 "FAILED: hung")
  if(NOT err MATCHES "${expected}")
    string(APPEND problems "no '${expected}' in the report; ")
  endif()
endforeach()
if(child AND EXISTS /proc/${child})
  file(READ /proc/${child}/cmdline alive)
  if(alive MATCHES "sleep")
    string(APPEND problems "the child ${child} is still running; ")
    execute_process(COMMAND kill -9 ${child})
  endif()
endif()
if(problems)
  message(FATAL_ERROR "hang report (${took} s): ${problems}\nstdout:\n${out}\nstderr:\n${err}")
endif()
message(STATUS "hang report after ${took} s, ${rc}")
