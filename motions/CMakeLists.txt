# pkm_motions: the motions an application asks the cell for (goals), as one reference timeline —
# queued, replaced from a future cycle, cancelled to rest, each goal checked on the robot's model
# before it is taken. Pure: no DDS, no I/O; the trajectory node is its DDS side.
pkm_add_library(pkm_motions
  SOURCES src/motion_queue.cc src/joint_goal.cc
  PUBLIC_DEPS pkm_references pkm_trajectory
  TEST test/motion_queue_test.cc test/joint_goal_test.cc)
