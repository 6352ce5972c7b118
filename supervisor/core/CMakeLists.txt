# pkm_supervisor_core: the supervisor's decisions that are not limit checks, as pure state
# (no DDS, no I/O, no allocation on the real-time path): today which rejections become events.
pkm_add_library(pkm_supervisor_core
  SOURCES src/rejection_summary.cc
  PUBLIC_DEPS pkm_supervisor_limits
  TEST test/rejection_summary_test.cc)
