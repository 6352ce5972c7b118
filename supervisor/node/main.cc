// supervisor: the supervisor component run alone (its code: supervisor_component.cc).
#include "supervisor_component.h"

int main(int argc, char** argv) {
  return pkm::cell::run_alone(pkm::supervisor::kSupervisor, argc, argv);
}
