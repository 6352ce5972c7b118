// logger: the logger component run alone (its code: logger_component.cc).
#include "cell_components.h"

int main(int argc, char** argv) {
  return pkm::cell::run_alone(pkm::cell::kLogger, argc, argv);
}
