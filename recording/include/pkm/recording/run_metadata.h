#pragma once
// What a recording says about its run, beside its messages: one MCAP Metadata record named
// "pkm-cell" that the logger writes at the start of every file, so that a report made from the
// file alone (pkmctl report) knows the robot's axes and home pose (the setpoints are offsets from
// home, the states absolute poses), the actuators' units, the rate, the graph and the version.
// Every value is a string (MCAP metadata): lists comma-separated, numbers in full precision.
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace pkm::recording {

inline constexpr const char* kRunMetadataName = "pkm-cell";
/// The names of the pose coordinates, in the order of the setpoints' (x, y, z, α) offsets.
inline constexpr const char* kAxisNames[4] = {"x", "y", "z", "alpha"};

struct RunMetadata {
  std::string version;                             ///< pkm-cell's
  std::string graph_name, graph_file, graph_text;  ///< the graph as loaded (text format)
  std::string robot;                               ///< the robot's name
  std::vector<std::string> axes;            ///< the pose's coordinates: "x", "y", "z", "alpha"
  std::vector<double> home;                 ///< the home pose, one value per axis
  std::vector<std::string> actuator_kinds;  ///< "rotary" (rad, N·m) or "linear" (m, N)
  bool redundant = false;                   ///< more actuators than pose coordinates
  std::string robot_text;                   ///< the robot's description file (robot.proto text)
  double internal_force_norm_max = 0;       ///< the supervisor's ‖(I − R)Γ‖ bound (0: off)
  double rate_hz = 0;
  std::string mode;  ///< "lockstep" or "realtime"
  std::string host;
  /// Per controller id: the names of its law's estimates (Effort.estimates, in order); key
  /// "estimates/<id>" in the map.
  std::map<std::string, std::vector<std::string>> estimate_names;

  /// Which of the (x, y, z, α) offsets the pose's coordinate `j` is, or −1.
  int axis_slot(std::size_t j) const;

  std::map<std::string, std::string> to_map() const;
  /// Missing keys stay at their defaults (a recording of an older version); nullopt when a
  /// number or list does not parse.
  static std::optional<RunMetadata> from_map(const std::map<std::string, std::string>& values);
};

}  // namespace pkm::recording
