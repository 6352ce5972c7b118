#pragma once
// A thesis experiment as a file: loaded and validated up front (every name, size and value,
// reported at its file:line:column), then run in-process through sim::ClosedLoop.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pkm/config/scenario.pb.h"
#include "pkm/config/text_proto.h"
#include "pkm/robots/robot_file.h"
#include "pkm/sim/closed_loop.h"

namespace pkm::scenarios {

// The one configuration loader (common/config) reports this library's errors too.
using config::ConfigError;
using config::TextProtoFile;

struct EstimateReport {
  std::string name;  ///< diagnostic name, e.g. "phi_hat[plate_mass_kg]"
  double final_value = 0;
  bool has_true_value = false;
  double true_value = 0;  ///< the plant's Φ entry of that name (with payload)
};

struct ControllerResult {
  std::string label, law;
  sim::RunResult run;
  std::vector<EstimateReport> estimates;
};

struct ScenarioResult {
  std::string name, robot, trajectory;
  int experiment = 0;
  double rate_hz = 0, duration_s = 0;
  std::vector<ControllerResult> controllers;
  /// For a pair: (baseline − proposed) / baseline × 100 of RMSE_T, RMSE_R, RMSE_J.
  bool has_improvement = false;
  double improvement_translation_pct = 0, improvement_rotation_pct = 0, improvement_joint_pct = 0;
};

/// The cycle count of an open-ended run: a bound no run reaches (24 days at 1 kHz), so that every
/// "the run is over at seq ≥ samples" test still holds — the plant's run-over state carries it.
inline constexpr long long kOpenEndedSamples = 2147483647;

class Scenario {
 public:
  /// Parses and validates `path`; throws ConfigError "file:line:column: what was expected".
  static Scenario load(const std::filesystem::path& path);
  /// The same from text (e.g. a scenario composed on the command line), named `origin` in errors.
  static Scenario parse(const std::string& origin, const std::string& text);

  const pkm::config::Scenario& spec() const { return spec_; }
  const std::filesystem::path& path() const { return path_; }
  /// The robot it runs: shipped (`robot: NAME`) or its own file (`robot_file`, then spec()
  /// holds the file's absolute path), loaded and checked once.
  const robots::RobotDescription& robot_description() const { return robot_->description; }
  robots::ParallelRobot robot() const { return robots::ParallelRobot(robot_->description); }
  const std::string& robot_name() const { return robot_->description.name; }
  /// The same scenario on another robot (a graph's robot_file), validated as a file would be.
  Scenario with_robot_file(const std::string& origin, const std::filesystem::path& file) const;

  // The parts of the loop, built from the file (what the cell's processes each take from it).
  robots::PlantDynamics make_plant() const;  ///< the true plant (model errors, realism, payload)
  sim::SensorActuatorRealism sensors_and_drives() const;
  std::vector<sim::PayloadEvent> payload_events() const;
  std::unique_ptr<controllers::Controller> make_law(int index) const;  ///< controller `index`
  /// Repeated to its duration; an open-ended scenario's: trajectory::Hold (home, at rest).
  std::unique_ptr<trajectory::Trajectory> make_trajectory() const;
  double rate_hz() const;  ///< the file's rate, or the robot's thesis rate
  /// No trajectory section: the cell holds the home pose and runs until it is stopped (a cell
  /// that stays up); `pkmctl sim` refuses it (there is no end to simulate).
  bool open_ended() const { return !spec_.has_trajectory(); }
  /// The cycles of a run: the trajectory's duration × rate + 1, or kOpenEndedSamples.
  long long samples() const;
  /// Φ that a motion is checked on before it moves (the trajectory at load, an open-ended
  /// cell's goals): the plant's parameters with its payload.
  ParameterVector feasibility_parameters() const;

  /// Runs every controller of the scenario (deterministic). With `csv_dir`, writes one CSV time
  /// series per controller (<name>_<label>.csv).
  ScenarioResult run(const std::filesystem::path& csv_dir = {}) const;
  /// The same scenario with its drives' command loss replaced by `command_loss` (the text of a
  /// CommandLoss message, e.g. "drop_probability: 0.02 burst_cycles: 40 burst_every_s: 2"),
  /// validated as a file would be. Throws ConfigError naming `origin` on a bad model.
  Scenario with_command_loss(const std::string& origin, const std::string& command_loss) const;

 private:
  Scenario() = default;
  static Scenario validate(Scenario s, const TextProtoFile& file);
  pkm::config::Scenario spec_;
  std::filesystem::path path_;
  std::shared_ptr<const robots::RobotFile> robot_;
};

/// Why a command-loss model is no model (a probability out of range, a burst not shorter than
/// its period, a delay without a probability or over 0.5 s): {field, what was expected}, or
/// nothing when it is one. Scenario files and graph files (plant.command_loss) both check it.
std::optional<std::pair<std::string, std::string>> command_loss_error(
    const pkm::config::CommandLoss& loss, double rate_hz);

/// The scenario files shipped with the project (scenarios/files/*.pbtxt), sorted.
std::vector<std::filesystem::path> shipped_scenarios();

/// One JSON object with every figure of the result (for scripts and regression checks).
std::string to_json(const ScenarioResult& result);
/// The human-readable RMSE table.
std::string to_table(const ScenarioResult& result);
/// Markdown: the header line(s) and one row per scenario (scenarios/README.md's experiments table).
std::string markdown_header();
std::string to_markdown_row(const ScenarioResult& result, const std::string& description);
/// Markdown: the lost-commands table (issue 11's acceptance): per scenario and controller, the
/// lossless RMSE_T, the one under `loss`, their ratio against `bound`, and any fault.
std::string loss_table_header(const std::string& loss, double bound);
std::string to_loss_table_rows(const Scenario& scenario, const ScenarioResult& lossless,
                               const ScenarioResult& lossy, double bound);

}  // namespace pkm::scenarios
