#pragma once
// One cycle of the controller node, without DDS: a state and its setpoint in, the effort out (the
// law's Γ with what the drives need to run its PD part over a missed command: gains, the
// reference now and a horizon ahead). The process (controller_main.cc) only moves messages.
#include <cstdint>
#include <memory>

#include <pkm/msg/pkm_msgs.h>

#include "pkm/sim/loop_parts.h"

namespace pkm::cell {

class ControllerCycle {
 public:
  /// `drives`: the scenario's drive realism (torque + PD or pure torque, the reference horizon).
  ControllerCycle(std::unique_ptr<controllers::Controller> law, double dt,
                  const sim::SensorActuatorRealism& drives);

  /// Cycles between the state and the setpoint the command's horizon looks at (0: none).
  int horizon_cycles() const noexcept { return horizon_; }
  /// RT. The effort answering `state` on `setpoint` of reference segment `segment` (`ahead`:
  /// the setpoint horizon_cycles() later of the same segment, or null), into every field of
  /// `effort` but its ids and stamps. The law restarts while the brakes are on and when the
  /// segment changes (returned in `restarted`). `corrupt_state`: the fault injector's NaN joints.
  /// False: the forward geometry of the measured joints failed (the effort is not ready).
  bool answer(const msg::JointState& state, const trajectory::CartesianSample& setpoint,
              const trajectory::CartesianSample* ahead, std::uint32_t segment, bool corrupt_state,
              msg::Effort& effort, bool& restarted) noexcept;

  sim::ControllerSide& side() noexcept { return side_; }

 private:
  sim::ControllerSide side_;
  double dt_;
  int n_, horizon_;
  bool torque_pd_;
  std::uint32_t segment_ = 0;
  JointVector q_, q_dot_, tau_, applied_;
  sim::TorquePdCommand drive_;
};

}  // namespace pkm::cell
