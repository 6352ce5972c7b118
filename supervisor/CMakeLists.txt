# supervisor/: the safety supervisor's pure libraries (no DDS, no I/O, no allocation on the
# real-time path) and its process.
#   limits/  pkm_supervisor_limits: per-cycle limit checks with typed verdicts
#   stop/    pkm_supervisor_stop: controlled stops (IEC 60204-1 categories 1 and 2)
#   core/    pkm_supervisor_core: SupervisorCore, the supervisor as a pure state machine
#   node/    the `supervisor` process: moves DDS messages in and out of the core
add_subdirectory(limits)
add_subdirectory(stop)
add_subdirectory(core)
add_subdirectory(node)
