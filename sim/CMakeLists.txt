# pkm_sim: the in-process closed loop (plant + sensors/drives + controller + trajectory).
pkm_add_library(pkm_sim
  SOURCES src/loop_parts.cc src/closed_loop.cc
  PUBLIC_DEPS pkm_controllers
  TEST test/closed_loop_test.cc test/controller_side_test.cc test/command_loss_test.cc
       test/drive_command_test.cc)
