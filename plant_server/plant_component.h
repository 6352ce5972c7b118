#pragma once
// The plant_server component: the simulated PKM behind the drive-bridge seam (plant_component.cc).
#include "component.h"

namespace pkm::plant_server {

extern const cell::Component kPlantServer;

}  // namespace pkm::plant_server
