#include "pkm/trajectory/trajectory.h"

namespace pkm::trajectory {

// Out of line so the vtable has one home.
Trajectory::~Trajectory() = default;

}  // namespace pkm::trajectory
