#pragma once
// Robot description files (idl/robot.proto, protobuf text): one's own robot of the four families
// RobotDescription covers. Loading checks the text (file:line:column, through the one config
// loader), every field (named where it was written), then the robot as a machine: closed at
// home, FK∘IK round trip, mass matrix positive definite and Jacobian conditioned over the stated
// workspace. A file that fails any of these is refused; nothing is filled in from another robot.
#include <filesystem>
#include <string>

#include "pkm/config/robot.pb.h"
#include "pkm/config/text_proto.h"
#include "pkm/robots/robot_description.h"

namespace pkm::robots {

/// A loaded robot: its description and what the file says beyond it (its sensors).
struct RobotFile {
  RobotDescription description;
  pkm::config::Robot spec;  ///< as written (sensors, notes)
  std::string origin;       ///< the file's path, or "robots/NAME.pbtxt (shipped)"
};

/// Parses, checks and converts `path`; throws config::ConfigError "file:line:column: what".
RobotFile load_robot_file(const std::filesystem::path& path);
/// The same from text, named `origin` in errors.
RobotFile parse_robot(const std::string& origin, const std::string& text);

/// The file form of a description (for `pkmctl robots export`, the start of one's own file).
pkm::config::Robot to_robot_spec(const RobotDescription& description);
/// The text of to_robot_spec(description), every number exact (17 significant digits).
std::string to_robot_text(const RobotDescription& description);

/// What the workspace check found (load_robot_file runs it; pkmctl robots prints it).
struct WorkspaceReport {
  int poses = 0;                     ///< poses checked (a grid over the workspace box)
  double worst_condition = 0.0;      ///< largest κ(Jm·diag(1, …, 1/ℓ))
  double min_transmission = 1.0;     ///< smallest chain transmission
  double max_round_trip = 0.0;       ///< largest |FK(IK(X)) − X| (m or rad)
  double min_mass_eigenvalue = 0.0;  ///< smallest eigenvalue of M(q) at nominal Φ
};
/// Checks `description` over its workspace box; on the first failure throws RobotError naming
/// the pose (offsets from home) and what failed ("chain 2 cannot close", "κ = 31 > 20", …).
WorkspaceReport check_workspace(const RobotDescription& description);

}  // namespace pkm::robots
