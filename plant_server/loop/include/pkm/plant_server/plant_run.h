#pragma once
// One run of the simulated plant, all but its messages: what arrived each cycle goes to the
// drives (behind the seam), what they applied is recorded and scored against the setpoint (the
// thesis's criteria, sim::TrackingMetrics); at the end, the run's totals.
//
// Scoring does not hold up the drives: a cycle whose setpoint has not arrived yet is kept (its
// truth and applied efforts, in a preallocated window) and scored when it comes, in cycle order,
// so the sums are the ones an in-process run makes. Only a full window makes the loop wait.
#include <optional>
#include <string>
#include <vector>

#include "pkm/plant_server/cycle_record.h"
#include "pkm/plant_server/latency_histogram.h"
#include "pkm/plant_server/loop_pacing.h"
#include "pkm/plant_server/simulated_drives.h"

namespace pkm::plant_server {

class PlantRun {
 public:
  /// Cycles that may wait for their setpoints: one second at 1 kHz, well within the window the
  /// trajectory streams ahead of the plant (runtime::kSetpointWindow), so a waiting cycle's
  /// setpoint is always on its way.
  static constexpr int kScoringWindow = 1024;

  /// `record_path` empty: no record.
  PlantRun(SimulatedDrives& drives, const std::string& record_path,
           int scoring_window = kScoringWindow);

  /// What arrived for a cycle's state.
  struct Arrival {
    bool answered = false;         ///< the command for this cycle arrived (in time)
    bool late = false;             ///< … or, not, a newer command for an earlier state did
    std::int64_t latency_ns = -1;  ///< state sent → command received, −1 if none
    int mode = -1;                 ///< the command's mode (msg::CommandMode), −1 if none
    DriveCommand command;          ///< … as the drives take it
    bool supervisor_lost = false;  ///< the supervisor's commands lost their liveliness
    int command_writers = 1;       ///< the writers of commands matched now
  };
  /// RT. The drives take the cycle's command or its absence, and the writers matched.
  DriveEvents arrive(const Arrival& arrival) noexcept;
  /// The cycle's efforts to the motors, recorded; cycles are applied in order from 0.
  void apply(long long k);

  /// Cycles applied and not yet scored; the oldest of them.
  long long unscored() const noexcept { return applied_ - scored_; }
  long long next_to_score() const noexcept { return scored_; }
  /// The window is full: no cycle may be applied before the oldest is scored.
  bool must_wait_for_setpoints() const noexcept { return unscored() >= window_; }
  /// RT. The oldest unscored cycle's setpoint did not come in time (a trajectory late by the
  /// whole window, or gone): that cycle goes unscored, the drives never wait for it (the metrics
  /// are over the cycles scored; RunTotals::samples says how many).
  void skip_oldest() noexcept {
    if (unscored() > 0) ++scored_, ++skipped_;
  }
  long long skipped() const noexcept { return skipped_; }
  /// RT. Scores the oldest unscored cycle against its setpoint.
  void score(const trajectory::CartesianSample& setpoint) noexcept;
  /// RT. Scores every waiting cycle whose setpoint `setpoint_of(k)` gives (null: not yet).
  template <class SetpointOf>
  void score_available(SetpointOf&& setpoint_of) noexcept {
    for (const trajectory::CartesianSample* s; unscored() > 0 && (s = setpoint_of(scored_));)
      score(*s);
  }

  long long missed_commands() const noexcept { return missed_; }
  /// Of those, cycles that applied a late command (realtime) instead of holding the last.
  long long late_commands() const noexcept { return late_; }
  RunTotals totals(bool fault, const LoopPacing& pacing) const;

 private:
  struct Unscored {  // what the metrics need of a cycle
    robots::PlantState state;
    robots::Kinematics truth;
    JointVector applied;
    bool clipped = false;
  };
  SimulatedDrives& drives_;
  sim::TrackingMetrics metrics_;
  std::optional<CycleRecord> record_;
  Arrival last_;
  long long missed_ = 0, late_ = 0;
  LatencyHistogram latency_;  // of the cycles answered in time
  int window_;
  std::vector<Unscored> unscored_;  // a ring of window_ cycles, by k % window_
  long long applied_ = 0, scored_ = 0, skipped_ = 0;
};

}  // namespace pkm::plant_server
