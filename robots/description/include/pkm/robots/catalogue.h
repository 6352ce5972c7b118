#pragma once
// The robots shipped with the project, loaded by name: the four of the thesis (spec §3), each a
// robot description file (robots/description/files/NAME.pbtxt, compiled in). One's own robot is
// a file of the same form (robot_file.h).
#include <string>
#include <string_view>
#include <vector>

#include "pkm/robots/parallel_robot.h"

namespace pkm::robots {

/// "delta", "veloce", "dual_v", "arrow".
std::vector<std::string_view> robot_names();
/// The named robot; throws RobotError listing the valid names for an unknown one.
RobotDescription robot_description(std::string_view name);
ParallelRobot make_robot(std::string_view name);
/// The shipped file's text (its comments included); throws RobotError as robot_description.
std::string shipped_robot_text(std::string_view name);

}  // namespace pkm::robots
