# supervisor/: the safety supervisor's pure libraries (no DDS, no I/O, no allocation on the
# real-time path). The supervisor process (nodes/cell/supervisor_main.cc) is a thin shell around
# them.
#   limits/  pkm_supervisor_limits: per-cycle limit checks with typed verdicts
#   stop/    pkm_supervisor_stop: controlled stops (IEC 60204-1 categories 1 and 2)
#   core/    pkm_supervisor_core: the supervisor's decisions beyond the checks (which rejections
#            become events)
add_subdirectory(limits)
add_subdirectory(stop)
add_subdirectory(core)
