// plant_server: the plant component run alone (its code: plant_component.cc).
#include "plant_component.h"

int main(int argc, char** argv) {
  return pkm::cell::run_alone(pkm::plant_server::kPlantServer, argc, argv);
}
