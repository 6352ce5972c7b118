#include "pkm/plant_server/plant_run.h"

namespace pkm::plant_server {

PlantRun::PlantRun(SimulatedDrives& drives, const std::string& record_path, int scoring_window)
    : drives_(drives),
      metrics_(drives.plant().plant().robot()),
      window_(scoring_window),
      unscored_(static_cast<std::size_t>(scoring_window)) {
  if (!record_path.empty())
    record_.emplace(record_path, drives.actuator_count(), drives.pose_dof());
  last_.command.law = sim::TorquePdCommand::torque(JointVector::Zero(drives.actuator_count()));
}

DriveEvents PlantRun::arrive(const Arrival& arrival) noexcept {
  last_ = arrival;
  DriveEvents e = arrival.answered || arrival.late ? drives_.command(arrival.command)
                                                   : drives_.no_command(arrival.supervisor_lost);
  missed_ += !arrival.answered;
  late_ += !arrival.answered && arrival.late;
  if (arrival.answered) latency_.add(arrival.latency_ns);
  // Latched: torque stays off for the rest of the run, the other writer gone or not.
  e.foreign_writer = drives_.command_writers(arrival.command_writers);
  e.command_writers = arrival.command_writers;
  return e;
}

void PlantRun::apply(long long k) {
  const auto& out = drives_.write_efforts();
  const auto& plant = drives_.plant();
  auto& u = unscored_[static_cast<std::size_t>(applied_ % window_)];
  u.state = plant.state();  // the truth at the cycle's sample, before the period moves it
  u.truth = plant.truth();
  u.applied = out.applied;
  u.clipped = out.clipped;
  ++applied_;
  if (record_)
    record_->add(k, last_.answered, last_.answered ? last_.latency_ns : -1,
                 last_.answered ? last_.mode : -1, out.commanded, out.applied, plant.state().X);
}

void PlantRun::score(const trajectory::CartesianSample& setpoint) noexcept {
  const auto& u = unscored_[static_cast<std::size_t>(scored_ % window_)];
  metrics_.add(setpoint, u.state, u.truth, u.applied, u.clipped);
  ++scored_;
}

RunTotals PlantRun::totals(bool fault, const LoopPacing& pacing) const {
  const auto r = metrics_.result();
  return {r.samples,
          r.rmse_translation_mm,
          r.rmse_rotation_deg,
          r.rmse_joint,
          missed_,
          pacing.clock_slips(),
          pacing.slipped().count() * 1e-6,
          fault,
          latency_.summary()};
}

}  // namespace pkm::plant_server
