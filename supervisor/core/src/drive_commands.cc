#include "pkm/supervisor/drive_commands.h"

#include <cmath>

#include "pkm/supervisor/plant_states.h"
#include "pkm/supervisor/resumption.h"

namespace pkm::supervisor {

bool drive_fields_ok(const msg::Effort& e, int n, Verdict& v) noexcept {
  for (int i = 0; i < n; ++i) {
    const double gains[] = {e.kp()[i], e.kd()[i]};
    const double rates[] = {e.qd_dot()[i], e.qd_ddot()[i], e.qd_delta_h()[i], e.qd_dot_h()[i],
                            e.qd_ddot_h()[i]};
    for (const double x : gains)
      if (!(x >= 0) || !std::isfinite(x)) {
        v = {Check::kNonFinite, i, x, 0.0, true, Input::kEffort};
        return false;
      }
    for (const double x : rates)
      if (!std::isfinite(x)) {
        v = {Check::kNonFinite, i, x, std::nan(""), true, Input::kEffort};
        return false;
      }
  }
  // The horizon: none, or up to a second (the drives interpolate across it).
  if (!(e.horizon_s() >= 0 && e.horizon_s() <= 1.0)) {
    v = {Check::kNonFinite, -1, e.horizon_s(), 1.0, true, Input::kEffort};
    return false;
  }
  return true;
}

DriveCommands::DriveCommands(const SupervisorConfig& config, int actuators, LimitChecker& checker,
                             SupervisorOutputs& out, const PlantStates& states,
                             const Resumption& resumption, const SupervisorClock& clock)
    : states_(&states),
      resumption_(&resumption),
      clock_(&clock),
      checker_(&checker),
      out_(&out),
      n_(actuators),
      torque_pd_(config.torque_pd),
      dt_(config.dt),
      applied_(JointVector::Zero(actuators)),
      box_min_(actuators),
      box_max_(actuators),
      held_(sim::TorquePdCommand::torque(JointVector::Zero(actuators))),
      held_q_(actuators),
      held_q_dot_(actuators),
      held_effort_(actuators) {
  command_.robot_id(config.robot_id);
  command_.actuator_count(static_cast<std::uint16_t>(actuators));
}

bool DriveCommands::send(msg::CommandMode mode, const JointVector& tau, const msg::Effort* law,
                         bool saturated) noexcept {
  // The state the command answers: the newest, or (a late effort) the one its law saw.
  const msg::JointState& state = states_->newest();
  const RecentState* late = states_->answered_by(law);
  command_.seq(late ? static_cast<std::uint64_t>(late->seq) : state.seq());
  command_.state_stamp_ns(late ? late->stamp_ns : state.stamp_ns());
  command_.mode(mode);
  const bool run = mode == msg::MODE_RUN;
  const bool pd = run && law && torque_pd_;
  if (pd) checker_->effort_box(tau, box_min_, box_max_);
  for (int i = 0; i < n_; ++i) {
    const double t = run ? tau[i] : 0.0;
    command_.tau()[i] = t;
    // The state tau answers, and (torque + PD) the law's feedback for the drives to keep
    // running over a missed command, within the box; else a pure torque command: box = tau.
    command_.q_at()[i] = late ? late->q[i] : state.q()[i];
    command_.qdot_at()[i] = late ? late->q_dot[i] : state.qdot()[i];
    command_.qd_dot()[i] = pd ? law->qd_dot()[i] : 0.0;
    command_.qd_ddot()[i] = pd ? law->qd_ddot()[i] : 0.0;
    command_.kp()[i] = pd ? law->kp()[i] : 0.0;
    command_.kd()[i] = pd ? law->kd()[i] : 0.0;
    command_.tau_min()[i] = pd ? box_min_[i] : t;
    command_.tau_max()[i] = pd ? box_max_[i] : t;
    command_.qd_delta_h()[i] = pd ? law->qd_delta_h()[i] : 0.0;
    command_.qd_dot_h()[i] = pd ? law->qd_dot_h()[i] : 0.0;
    command_.qd_ddot_h()[i] = pd ? law->qd_ddot_h()[i] : 0.0;
  }
  command_.horizon_s(pd ? law->horizon_s() : 0.0);
  command_.supervisor_stamp_ns(clock_->now_ns);
  // A reset waiting for the drives: torque-off commands carry it (CiA 402 fault reset) until a
  // state says their fault is gone.
  std::uint16_t control = 0;
  if (resumption_->resetting() && mode == msg::MODE_TORQUE_OFF)
    control |= msg::COMMAND_CONTROL_FAULT_RESET;
  if (run && saturated) control |= msg::COMMAND_CONTROL_SATURATED;
  if (ending_ && mode == msg::MODE_TORQUE_OFF) control |= msg::COMMAND_CONTROL_ENDING;
  command_.control(control);
  out_->command(command_);
  answered_ = static_cast<long long>(command_.seq());
  if (run)
    applied_ = tau;
  else
    applied_.setZero();
  // The rate limit's baseline is what the drives apply, whoever computed it.
  (void)checker_->set_last_output(applied_);
  return late != nullptr;
}

const JointVector& DriveCommands::drives_effort() noexcept {
  // Fresh (the last command answers the previous state) or not driving: the last command's tau.
  const msg::JointState& state = states_->newest();
  const long long age =
      states_->have() ? states_->seq() - static_cast<long long>(command_.seq()) : 0;
  if (command_.mode() != msg::MODE_RUN || answered_ < 0 || age <= 1) return applied_;
  // Held over missed cycles (realtime: a take-over follows unanswered states): the drives run its
  // law's feedback on their fresh measurement (sim/drive_command.h); the new controller's first
  // command continues that, not the older command's tau.
  auto load = [this](JointVector& v, const auto& from) {
    for (int i = 0; i < n_; ++i) v[i] = from[i];
  };
  load(held_.tau, command_.tau());
  load(held_.q_at, command_.q_at());
  load(held_.q_dot_at, command_.qdot_at());
  load(held_.qd_dot, command_.qd_dot());
  load(held_.qd_ddot, command_.qd_ddot());
  load(held_.kp, command_.kp());
  load(held_.kd, command_.kd());
  load(held_.tau_min, command_.tau_min());
  load(held_.tau_max, command_.tau_max());
  held_.horizon_s = command_.horizon_s();
  load(held_.qd_delta_h, command_.qd_delta_h());
  load(held_.qd_dot_h, command_.qd_dot_h());
  load(held_.qd_ddot_h, command_.qd_ddot_h());
  load(held_q_, state.q());
  load(held_q_dot_, state.qdot());
  (void)sim::drive_effort(held_, held_q_, held_q_dot_, static_cast<double>(age) * dt_,
                          held_effort_);
  for (int i = 0; i < n_; ++i)
    if (!std::isfinite(held_effort_[i])) return applied_;
  return held_effort_;
}

}  // namespace pkm::supervisor
