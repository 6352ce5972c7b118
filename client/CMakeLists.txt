# pkm_client: an application's side of a running cell — motions sent as goals, their answers
# followed (pkmctl move, examples/goal_client). Touches DDS through pkm_runtime only.
pkm_add_library(pkm_client
  SOURCES src/motion_client.cc src/waypoint_file.cc
  TEST test/waypoint_file_test.cc test/motion_client_test.cc
  PUBLIC_DEPS pkm_runtime pkm_types)
