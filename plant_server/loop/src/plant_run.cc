#include "pkm/plant_server/plant_run.h"

namespace pkm::plant_server {

PlantRun::PlantRun(SimulatedDrives& drives, const std::string& record_path)
    : drives_(drives), metrics_(drives.plant().plant().robot()) {
  if (!record_path.empty())
    record_.emplace(record_path, drives.actuator_count(), drives.pose_dof());
  last_.command.effort = JointVector::Zero(drives.actuator_count());
}

DriveEvents PlantRun::arrive(const Arrival& arrival) noexcept {
  last_ = arrival;
  DriveEvents e = arrival.answered ? drives_.command(arrival.command)
                                   : drives_.no_command(arrival.supervisor_lost);
  missed_ += !arrival.answered;
  // Latched: torque stays off for the rest of the run, the other writer gone or not.
  e.foreign_writer = drives_.command_writers(arrival.command_writers);
  e.command_writers = arrival.command_writers;
  return e;
}

void PlantRun::apply(long long k, const trajectory::CartesianSample& setpoint) {
  const auto& out = drives_.write_efforts();
  const auto& plant = drives_.plant();
  metrics_.add(setpoint, plant.state(), plant.truth(), out.applied, out.clipped);
  if (record_)
    record_->add(k, last_.answered, last_.answered ? last_.latency_ns : -1,
                 last_.answered ? last_.mode : -1, out.commanded, out.applied, plant.state().X);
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
          fault};
}

}  // namespace pkm::plant_server
