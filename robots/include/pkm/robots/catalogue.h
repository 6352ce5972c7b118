#pragma once
// The four robots of the thesis (spec §3), with the geometry we chose where the thesis is silent.
// Each description's geometry_note says what was chosen; robots/README.md's table repeats it.
#include <string_view>
#include <vector>

#include "pkm/robots/parallel_robot.h"

namespace pkm::robots {

RobotDescription delta_description();   ///< EPFL Delta, 3 DOF, 3 rotary (Table 5.1)
RobotDescription veloce_description();  ///< LIRMM VELOCE, 3T1R, 4 rotary (Table 5.2)
RobotDescription dual_v_description();  ///< Dual-V, planar 3 DOF, 4 rotary (Table 5.3)
RobotDescription arrow_description();   ///< ARROW module, 3T1R, 6 linear (Table 5.4)

/// "delta", "veloce", "dual_v", "arrow".
std::vector<std::string_view> robot_names();
/// The named robot; throws RobotError listing the valid names for an unknown one.
ParallelRobot make_robot(std::string_view name);
RobotDescription robot_description(std::string_view name);

}  // namespace pkm::robots
