# pkm_controllers: the control laws of spec §4 behind one interface, and their registry.
# Pure: Eigen only; step() allocates nothing.
pkm_add_library(pkm_controllers
  SOURCES src/parameters.cc src/parameter_estimate.cc src/controller.cc src/hand_over.cc src/baselines.cc
          src/dcal.cc src/rise.cc src/l1.cc src/registry.cc src/starting_gains.cc
  PUBLIC_DEPS pkm_references
  TEST test/controllers_test.cc test/l1_test.cc)
