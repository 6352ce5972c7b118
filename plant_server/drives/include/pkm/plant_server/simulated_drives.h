#pragma once
// The simulated drive set behind the drive-bridge seam: sim::PlantSide (true dynamics, sensors,
// drive saturation and delay) for the motors and encoders, DriveGuard for the drives' watchdog
// and latched fault, and ideal holding brakes. Deterministic, allocation-free per cycle.
//
// The plant advances over a period between write_efforts() and the next read_encoders(), as a
// real axis moves between the drive's output and its next encoder sample: the cycle's scoring
// and record see the state the efforts were computed for, and the last cycle of a run is not
// integrated (nothing would read it).
#include <memory>

#include "pkm/plant_server/drive_bridge.h"
#include "pkm/plant_server/drive_guard.h"
#include "pkm/sim/loop_parts.h"

namespace pkm::scenarios {
class Scenario;
}

namespace pkm::plant_server {

class SimulatedDrives final : public DriveBridge {
 public:
  /// `hold_cycles`: cycles a missing command is held before the watchdog latches a fault.
  SimulatedDrives(sim::PlantSide plant, int hold_cycles);

  int actuator_count() const noexcept override { return n_; }
  int pose_dof() const noexcept override { return m_; }
  [[nodiscard]] ReadStatus read_encoders(double t, Encoders& out) noexcept override;
  DriveEvents command(const DriveCommand& command) noexcept override;
  DriveEvents no_command(bool supervisor_lost) noexcept override;
  bool command_writers(int matched) noexcept override { return guard_.writers(matched); }
  const AppliedEffort& write_efforts() noexcept override;
  std::uint32_t status_word() const noexcept override;

  /// The simulator's truth (state and kinematics at the last read), for scoring the run.
  const sim::PlantSide& plant() const noexcept { return side_; }
  const DriveGuard& guard() const noexcept { return guard_; }
  bool brakes_on() const noexcept { return brakes_; }
  /// The last write_efforts().
  const AppliedEffort& applied() const noexcept { return out_; }

 private:
  sim::PlantSide side_;
  DriveGuard guard_;
  int n_, m_;
  sim::TorquePdCommand target_;  // the last command (zero if it disabled), held while none comes
  long long age_ = 0;            // cycles since target_'s state
  bool saturated_ = false;       // the last command was clipped by the supervisor
  JointVector q_, q_dot_;        // the encoders at this cycle's start
  AppliedEffort out_;
  bool enabled_ = true;  // the last command enabled the drives (torque on)
  bool held_ = false;    // no command this cycle
  bool brakes_ = false;
  bool period_pending_ = false;  // efforts written, the plant not yet advanced over the period
};

/// The drives of `scenario`'s true plant (its sensors and drives, its payload events), started
/// at rest at its trajectory's start pose; nullptr if that pose is unreachable.
std::unique_ptr<SimulatedDrives> simulated_drives_for(const scenarios::Scenario& scenario,
                                                      double dt, int hold_cycles);

}  // namespace pkm::plant_server
