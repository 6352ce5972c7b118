// controller: the controller component run alone (its code: controller_component.cc).
#include "cell_components.h"

int main(int argc, char** argv) {
  return pkm::cell::run_alone(pkm::cell::kController, argc, argv);
}
