#include "controller_cycle.h"

#include <algorithm>
#include <cmath>

namespace pkm::cell {

ControllerCycle::ControllerCycle(std::unique_ptr<controllers::Controller> law, double dt,
                                 const sim::SensorActuatorRealism& drives)
    : side_(std::move(law), dt),
      dt_(dt),
      n_(side_.law().num_actuators()),
      horizon_(drives.torque_pd ? static_cast<int>(std::lround(drives.reference_horizon_s / dt))
                                : 0),
      torque_pd_(drives.torque_pd),
      q_(n_),
      q_dot_(n_),
      tau_(n_),
      applied_(n_) {}

bool ControllerCycle::answer(const msg::JointState& state,
                             const trajectory::CartesianSample& setpoint,
                             const trajectory::CartesianSample* ahead, std::uint32_t segment,
                             bool corrupt_state, msg::Effort& effort, bool& restarted) noexcept {
  for (int i = 0; i < n_; ++i) {
    q_[i] = state.q()[i];
    q_dot_[i] = state.qdot()[i];
    applied_[i] = state.applied()[i];
  }
  if (corrupt_state) q_.setConstant(std::nan(""));
  restarted = segment != segment_;  // a re-timed reference: the law starts afresh
  segment_ = segment;
  if (restarted || (state.flags() & msg::STATE_FLAG_BRAKES_ON)) side_.restart();  // no windup
  const sim::DriveFeedback drives{(state.flags() & msg::STATE_FLAG_COMMAND_HELD) != 0,
                                  (state.flags() & msg::STATE_FLAG_SATURATED) != 0, &applied_};
  const double t = static_cast<double>(state.seq()) * dt_;
  // No kinematics of the measured joints, no effort: not ready (the supervisor treats it as a
  // missing effort), never a "ready" zero (on the Delta: no gravity support).
  const bool ok = side_.step(t, q_, q_dot_, setpoint, drives, tau_) == robots::GeometryStatus::kOk;
  if (ok && ahead && horizon_ > 0) (void)side_.look_ahead(*ahead, horizon_ * dt_);
  side_.drive_command(q_, q_dot_, tau_, !torque_pd_, drive_);
  effort.seq(state.seq());
  effort.state_stamp_ns(state.stamp_ns());
  effort.actuator_count(static_cast<std::uint16_t>(n_));
  effort.ready(ok);
  effort.segment(segment);
  effort.horizon_s(drive_.horizon_s);
  // The law's estimates (adaptive parameters, observer states), in its diagnostics' order.
  const auto estimates = side_.law().diagnostics();
  const std::size_t count = std::min<std::size_t>(estimates.size(), msg::MAX_ESTIMATES);
  effort.estimate_count(static_cast<std::uint16_t>(count));
  for (std::size_t i = 0; i < count; ++i) effort.estimates()[i] = estimates[i].value;
  for (int i = 0; i < n_; ++i) {
    effort.tau()[i] = tau_[i];
    effort.kp()[i] = drive_.kp[i];
    effort.kd()[i] = drive_.kd[i];
    effort.qd_dot()[i] = drive_.qd_dot[i];
    effort.qd_ddot()[i] = drive_.qd_ddot[i];
    effort.qd_delta_h()[i] = drive_.qd_delta_h[i];
    effort.qd_dot_h()[i] = drive_.qd_dot_h[i];
    effort.qd_ddot_h()[i] = drive_.qd_ddot_h[i];
  }
  return ok;
}

}  // namespace pkm::cell
