#pragma once
// The components of nodes/cell: the trajectory, the controller host and the logger.
#include "component.h"

namespace pkm::cell {

extern const Component kTrajectory;  ///< trajectory_component.cc
extern const Component kController;  ///< controller_component.cc
extern const Component kLogger;      ///< logger_component.cc

}  // namespace pkm::cell
