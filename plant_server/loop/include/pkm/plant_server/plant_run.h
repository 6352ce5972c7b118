#pragma once
// One run of the simulated plant, all but its messages: what arrived each cycle goes to the
// drives (behind the seam), what they applied is scored against the setpoint (the thesis's
// criteria, sim::TrackingMetrics) and recorded; at the end, the run's totals.
#include <optional>
#include <string>

#include "pkm/plant_server/cycle_record.h"
#include "pkm/plant_server/loop_pacing.h"
#include "pkm/plant_server/simulated_drives.h"

namespace pkm::plant_server {

class PlantRun {
 public:
  /// `record_path` empty: no record.
  PlantRun(SimulatedDrives& drives, const std::string& record_path);

  /// What arrived for a cycle's state.
  struct Arrival {
    bool answered = false;         ///< the command for this cycle arrived (in time)
    std::int64_t latency_ns = -1;  ///< state sent → command received, −1 if none
    int mode = -1;                 ///< the command's mode (msg::CommandMode), −1 if none
    DriveCommand command;          ///< … as the drives take it
    bool supervisor_lost = false;  ///< the supervisor's commands lost their liveliness
    int command_writers = 1;       ///< the writers of commands matched now
  };
  /// RT. The drives take the cycle's command or its absence, and the writers matched.
  DriveEvents arrive(const Arrival& arrival) noexcept;
  /// The cycle's efforts to the motors, scored against its setpoint and recorded.
  void apply(long long k, const trajectory::CartesianSample& setpoint);

  long long missed_commands() const noexcept { return missed_; }
  RunTotals totals(bool fault, const LoopPacing& pacing) const;

 private:
  SimulatedDrives& drives_;
  sim::TrackingMetrics metrics_;
  std::optional<CycleRecord> record_;
  Arrival last_;
  long long missed_ = 0;
};

}  // namespace pkm::plant_server
