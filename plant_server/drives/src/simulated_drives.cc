#include "pkm/plant_server/simulated_drives.h"

#include "pkm/references/joint_reference.h"
#include "pkm/scenarios/scenario.h"

namespace pkm::plant_server {

using robots::GeometryStatus;

SimulatedDrives::SimulatedDrives(sim::PlantSide plant, int hold_cycles)
    : side_(std::move(plant)),
      guard_(hold_cycles),
      n_(side_.plant().robot().num_actuators()),
      m_(side_.plant().robot().num_dof()) {
  target_ = sim::TorquePdCommand::torque(JointVector::Zero(n_));
  q_ = q_dot_ = JointVector::Zero(n_);
  out_.commanded = JointVector::Zero(n_);
  out_.applied = JointVector::Zero(n_);
}

ReadStatus SimulatedDrives::read_encoders(double t, Encoders& out) noexcept {
  if (period_pending_) {
    period_pending_ = false;
    // Braked, the platform is held where it is (ideal brakes); else it moves under the efforts
    // applied over the period (zero-order hold).
    if (brakes_)
      side_.hold_brakes();
    else if (side_.integrate(out_.applied) != GeometryStatus::kOk)
      return ReadStatus::kFailed;
  }
  if (side_.measure(t, out.q, out.q_dot) != GeometryStatus::kOk) return ReadStatus::kOutOfWorkspace;
  out.X = side_.state().X;
  q_ = out.q;  // the drives' own measurement, for this cycle's command law
  q_dot_ = out.q_dot;
  return ReadStatus::kOk;
}

DriveEvents SimulatedDrives::command(const DriveCommand& command) noexcept {
  held_ = false;
  enabled_ = command.enable;
  age_ = command.age;
  saturated_ = enabled_ && command.saturated;
  if (enabled_)
    target_ = command.law;
  else
    target_ = sim::TorquePdCommand::torque(JointVector::Zero(n_));
  return guard_.cycle(true, command.fault_reset, false);
}

DriveEvents SimulatedDrives::no_command(bool supervisor_lost) noexcept {
  held_ = true;  // target_ is kept: the last command's law runs on, one cycle older
  ++age_;
  return guard_.cycle(false, false, supervisor_lost);
}

const AppliedEffort& SimulatedDrives::write_efforts() noexcept {
  // What is held after a torque-off cycle is no torque: a command must bring it back.
  if (!guard_.torque_allowed()) target_ = sim::TorquePdCommand::torque(JointVector::Zero(n_));
  const bool boxed = sim::drive_effort(target_, q_, q_dot_, static_cast<double>(age_) * side_.dt(),
                                       out_.commanded);
  side_.actuate(out_.commanded, out_.applied, out_.clipped);
  out_.clipped = out_.clipped || boxed || (saturated_ && !held_);
  // Torque off (a command, the drive watchdog or a lost supervisor, a foreign writer) engages
  // the brakes; the fault reset's own cycle applies no torque but keeps them released.
  brakes_ = guard_.foreign_writer() || guard_.drive_fault() || !enabled_;
  period_pending_ = true;
  return out_;
}

std::uint32_t SimulatedDrives::status_word() const noexcept {
  return kStatusSimulated | (brakes_ ? kStatusBrakesOn : kStatusTorqueOn) |
         (held_ ? kStatusCommandHeld : 0u) | (guard_.drive_fault() ? kStatusDriveFault : 0u) |
         (!brakes_ && out_.clipped ? kStatusSaturated : 0u);
}

std::unique_ptr<SimulatedDrives> simulated_drives_for(const scenarios::Scenario& scenario,
                                                      double dt, int hold_cycles) {
  auto plant = scenario.make_plant();
  references::JointReference start;
  robots::Kinematics k_start;
  if (references::joint_reference(plant.robot(), scenario.make_trajectory()->sample(0.0), start,
                                  k_start) != GeometryStatus::kOk)
    return nullptr;
  return std::make_unique<SimulatedDrives>(
      sim::PlantSide(std::move(plant), scenario.sensors_and_drives(), scenario.payload_events(),
                     start.X, dt),
      hold_cycles);
}

}  // namespace pkm::plant_server
