#pragma once
// A run as its recording holds it, decoded with the recording's own schemas (the IDL text each
// channel names: a recording of an older version decodes by its own field names), laid out per
// recorded cycle for plotting: the pose against its reference, the joints against theirs, the
// command against its box, the active law's estimates, missed commands, deadline misses, and the
// moments of stops, trips, resets, swaps and failovers. Pure: a file in, numbers out.
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pkm/recording/run_metadata.h"

namespace pkm::report {

/// An event of the run on the time axis.
struct Mark {
  double t = 0;
  std::string kind;  ///< "stop", "trip", "reset", "resumed", "swap", "failover", "event"
  std::string reason, node, text;
  int stop_category = -1;  ///< 0, 1, 2, or −1 (no stop)
};

/// The plant's own result, as it published it.
struct PlantResult {
  double rmse_translation_mm = 0, rmse_rotation_deg = 0, rmse_joint = 0;
  long long samples = 0, missed_commands = 0;
  double latency_median_us = 0, latency_p99_us = 0;
  bool fault = false;
};

struct RunData {
  std::string label;  ///< what the run is called in figures: its folder's or file's name
  std::filesystem::path source;
  std::optional<recording::RunMetadata> meta;  ///< absent in recordings before issue 31
  int actuators = 0;
  // One row per recorded cycle (state seq), in seq order. Task space: (x, y, z, α) offsets from
  // home (NaN: an axis the robot lacks, or no reference for that cycle). Joint space and efforts:
  // one column per actuator (NaN: none recorded).
  std::vector<long long> seq;
  std::vector<double> t;  ///< the state's time (s)
  std::vector<std::array<double, 4>> x, xd;
  std::vector<std::vector<double>> q, qd, tau, tau_min, tau_max;
  std::vector<int> held;  ///< 1: the plant held the last command (none fresh)
  /// Redundant robots: ‖(I − R)τ‖ of the command at the measured pose [4.47] (the robot's model
  /// from the recorded description), and the supervisor's bound (0: none); empty otherwise.
  std::vector<double> internal_force;
  double internal_force_bound = 0;
  // The estimates of the controller driving at each cycle (estimate_count columns).
  std::vector<double> estimate_t;
  std::vector<std::vector<double>> estimates;
  std::vector<std::string> estimate_names;  ///< of the first law whose estimates are drawn
  // Per node: (t, cumulative deadline misses) from its status.
  std::vector<std::pair<std::string, std::vector<std::array<double, 2>>>> deadline_misses;
  std::vector<Mark> marks;
  std::optional<PlantResult> result;
  std::vector<std::string> notes;  ///< what could not be drawn, and why
};

/// Reads RUN.mcap, or RUN_DIR's run.mcap (or its split series, in order). Throws
/// std::runtime_error naming the file and what is wrong with it.
RunData load_run(const std::filesystem::path& file_or_dir);

}  // namespace pkm::report
