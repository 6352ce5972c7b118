// trajectory: the trajectory component run alone (its code: trajectory_component.cc).
#include "cell_components.h"

int main(int argc, char** argv) {
  return pkm::cell::run_alone(pkm::cell::kTrajectory, argc, argv);
}
