# Google Benchmark programs (not tests: nothing here is registered with CTest). Built with the
# tree's build type (RelWithDebInfo by default: -O2 -g, so perf/callgrind see symbols).
#   law_step_bench  Controller::step() of every law on every robot, plus the host-side FK and
#                   joint-reference work and an inverse-geometry baseline.
#   sim_bench       closed-loop simulator throughput (control steps/s) per robot.
# See bench/README.md for how to run them and the targets.
foreach(bench law_step_bench sim_bench)
  add_executable(${bench} ${bench}.cc)
  target_link_libraries(${bench} PRIVATE pkm_sim pkm_robot_description benchmark::benchmark
    $<BUILD_INTERFACE:pkm_warnings>)
endforeach()

# supervisor_check_bench  the safety supervisor's LimitChecker::check_state + check_effort per
#                         cycle on every robot, plus an inverse-geometry baseline.
add_executable(supervisor_check_bench supervisor_check_bench.cc)
target_link_libraries(supervisor_check_bench PRIVATE pkm_supervisor_limits pkm_robot_description
  benchmark::benchmark
  $<BUILD_INTERFACE:pkm_warnings>)

# periodic_loop_bench  the host's floor for a periodic loop: lateness of bare absolute-time
#                      wake-ups (SCHED_FIFO), the baseline of the cell's deadline misses.
add_executable(periodic_loop_bench periodic_loop_bench.cc)
target_link_libraries(periodic_loop_bench PRIVATE $<BUILD_INTERFACE:pkm_warnings>)
