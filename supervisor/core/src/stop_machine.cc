#include "pkm/supervisor/stop_machine.h"

#include <cmath>
#include <cstdio>

#include "pkm/supervisor/controller_watchdog.h"
#include "pkm/supervisor/drive_commands.h"
#include "pkm/supervisor/event_raiser.h"
#include "pkm/supervisor/plant_states.h"
#include "pkm/supervisor/resumption.h"

namespace pkm::supervisor {

StopMachine::StopMachine(const robots::ParallelRobot& robot, const SupervisorConfig& config,
                         Parts parts)
    : robot_(&robot),
      config_(&config),
      parts_(parts),
      n_(robot.num_actuators()),
      stop1_(robot, config.dt, config.stop1),
      stop2_(robot, config.dt, config.stop2),
      probe_(robot, config.limits, config.dt),
      q_(n_),
      q_dot_(n_),
      tau_(n_),
      out_tau_(n_),
      X_(robot.num_dof()) {}

msg::NodeState StopMachine::node_state() const noexcept {
  switch (mode_) {
    case Mode::kReady:
      return msg::NODE_READY;
    case Mode::kRunning:
      return msg::NODE_RUNNING;
    case Mode::kStopping:
      return msg::NODE_STOPPING;
    case Mode::kHolding:
      return msg::NODE_HOLDING;
    case Mode::kStopped:
      break;
  }
  return fault_ ? msg::NODE_FAULT : msg::NODE_STOPPED;
}

void StopMachine::set_mode(Mode mode, std::string_view why) noexcept {
  const long long seq = parts_.states.seq();
  // The reference pauses where the controller stopped driving: a reset re-enters it there.
  if (mode_ == Mode::kRunning && mode != Mode::kRunning) paused_at_ = seq;
  // The watchdog's "nothing forwarded" count starts when the controller may drive again.
  if (mode == Mode::kRunning && mode_ != Mode::kRunning) parts_.watchdog.on_forwarded(seq);
  mode_ = mode;
  parts_.out.mode_changed(why);
}

void StopMachine::torque_off(std::string_view why) noexcept {
  parts_.resumption.cancel();
  stopping_ = nullptr;
  set_mode(Mode::kStopped, why);
}

void StopMachine::shutdown(std::string_view why) noexcept {
  if (ending_) return;
  ending_ = true;
  parts_.resumption.cancel();
  parts_.commands.set_ending();
  const bool moving = !at_rest();
  parts_.events.raise(msg::REASON_SHUTDOWN, moving ? msg::STOP_CAT1 : msg::STOP_NONE, -1,
                      std::nan(""), std::nan(""), "cell ending (%.*s): %s",
                      static_cast<int>(why.size()), why.data(),
                      moving ? "category 1 stop to rest, then torque off" : "at rest already");
  if (moving && !(mode_ == Mode::kStopping && stopping_ == &stop1_))
    stop(msg::STOP_CAT1, "cell ending");
}

void StopMachine::stop(msg::StopCategory stop, std::string_view why) noexcept {
  parts_.resumption.cancel();
  if (stop == msg::STOP_CAT0 || !parts_.states.have()) {
    torque_off(why);
    return;
  }
  ControlledStop* s = stop == msg::STOP_CAT2 ? &stop2_ : &stop1_;
  parts_.states.load(q_, q_dot_, X_);
  PoseVector X_dot = PoseVector::Zero(X_.size());
  if (robot_->try_kinematics_from_joints(q_, q_dot_, X_, k_measured_) ==
      robots::GeometryStatus::kOk)
    X_dot = k_measured_.X_dot;
  const long long seq = parts_.states.seq();
  const auto status = s->start(static_cast<double>(seq) * config_->dt, q_, q_dot_, X_, X_dot,
                               parts_.commands.applied());
  if (status != StopStatus::kOk && status != StopStatus::kReferenceFault) {
    parts_.events.raise(msg::REASON_INTERNAL_ERROR, msg::STOP_CAT0, -1, std::nan(""), std::nan(""),
                        "controlled stop could not start: torque off");
    torque_off(why);
    return;
  }
  if (stopping_ && stopping_ != s) stopping_->reset();
  stopping_ = s;
  char line[128];
  std::snprintf(line, sizeof line, "cycle %lld: category %d stop: predicted %.3f s, %.1f mm", seq,
                s->category(), s->predicted_stopping_time_s(),
                1e3 * s->predicted_stopping_distance_m());
  parts_.out.note(line);
  set_mode(Mode::kStopping, why);
}

void StopMachine::trip(const Verdict& v, msg::StopCategory stop) noexcept {
  if (stop == msg::STOP_NONE) return;  // rejections: the core's
  // A hold is watched as closely as the motion: any trip during it is torque off.
  if (mode_ == Mode::kHolding) stop = msg::STOP_CAT0;
  // Once stopping or stopped, a check that persists (the platform still outside its box) is not
  // a new event every cycle: the first of each check is raised, the rest counted.
  const bool stopped_already = mode_ != Mode::kRunning && mode_ != Mode::kReady;
  const long long count = ++trips_[static_cast<int>(v.check)];
  if (stopped_already && count > 1 && stop != msg::STOP_CAT0) return;
  char text[160];
  format_verdict(text, sizeof text, v);
  parts_.events.raise(event_reason(v.check), stop, v.actuator, v.value, v.limit, "%s", text);
  parts_.resumption.cancel();
  if (mode_ == Mode::kStopped) return;
  if (!fault_) {
    fault_ = true;
    fault_cause_ = to_string(v.check);
  }
  // A stop already under way continues, unless this trip asks for a harder one.
  if ((mode_ == Mode::kStopping || mode_ == Mode::kHolding) && stop != msg::STOP_CAT0) return;
  this->stop(stop, fault_cause_);
}

void StopMachine::latch(std::string_view cause) noexcept {
  fault_ = true;
  fault_cause_ = cause;
}

void StopMachine::clear_for_resume() noexcept {
  if (stopping_) stopping_->reset();
  stopping_ = nullptr;
  trips_.fill(0);
  fault_ = false;
  fault_cause_ = {};
}

void StopMachine::end_of_run() noexcept {
  if (mode_ == Mode::kRunning || mode_ == Mode::kReady) mode_ = Mode::kStopped;
  parts_.out.mode_changed("end of run");
}

void StopMachine::command() noexcept {
  if (mode_ == Mode::kStopped) {
    parts_.commands.send(msg::MODE_TORQUE_OFF, out_tau_);
    return;
  }
  run_stop();
}

// Torque + PD: the stop's own feedback and its profile's reference (exact to its end), so that
// over a missed command the drives keep braking along the profile and hold where it ends rather
// than hold a braking torque past standstill; the same box checks as a controller's.
const msg::Effort* StopMachine::stop_drive_law() noexcept {
  if (!config_->torque_pd || !stopping_->drive_law(config_->reference_horizon_s, stop_law_))
    return nullptr;
  stop_effort_.seq(parts_.states.newest().seq());
  for (int i = 0; i < n_; ++i) {
    stop_effort_.kp()[i] = stop_law_.kp[i];
    stop_effort_.kd()[i] = stop_law_.kd[i];
    stop_effort_.qd_dot()[i] = stop_law_.qd_dot[i];
    stop_effort_.qd_ddot()[i] = stop_law_.qd_ddot[i];
    stop_effort_.qd_delta_h()[i] = stop_law_.qd_delta_h[i];
    stop_effort_.qd_dot_h()[i] = stop_law_.qd_dot_h[i];
    stop_effort_.qd_ddot_h()[i] = stop_law_.qd_ddot_h[i];
  }
  stop_effort_.horizon_s(stop_law_.horizon_s);
  Verdict v;
  return drive_fields_ok(stop_effort_, n_, v) ? &stop_effort_ : nullptr;  // else pure torque
}

// A cycle of a controlled stop or hold.
void StopMachine::run_stop() noexcept {
  parts_.states.load(q_, q_dot_, X_);
  const double t = static_cast<double>(parts_.states.seq()) * config_->dt;
  const auto status = stopping_->step(t, q_, q_dot_, out_tau_);
  if (status != StopStatus::kOk || stopping_->overdue(t)) {
    parts_.events.raise(msg::REASON_INTERNAL_ERROR, msg::STOP_CAT0, -1, std::nan(""), std::nan(""),
                        "controlled stop failed: torque off");
    torque_off("controlled stop failed");
    parts_.commands.send(msg::MODE_TORQUE_OFF, out_tau_);
    return;
  }
  // A stop's or hold's effort passes the same checks as a controller's (effort and rate limits,
  // internal force, finite; saturated where the graph says so). One it cannot make within them
  // is no safe stop: torque off (category 0).
  tau_ = out_tau_;
  const auto& r = parts_.checker.check_effort(parts_.states.newest().seq(), tau_, out_tau_);
  if (r.tripped) {
    const Verdict v = r.trip_verdict();
    char text[160];
    format_verdict(text, sizeof text, v);
    parts_.events.raise(event_reason(v.check), msg::STOP_CAT0, v.actuator, v.value, v.limit,
                        "the %s effort fails %s: torque off", to_string(mode_), text);
    torque_off("stop effort out of limits");
    parts_.commands.send(msg::MODE_TORQUE_OFF, out_tau_);
    return;
  }
  if (mode_ == Mode::kHolding && stopping_->hold_drift_m() > config_->hold_drift_max_m) {
    parts_.events.raise(
        msg::REASON_WORKSPACE_LIMIT, msg::STOP_CAT0, -1, stopping_->hold_drift_m(),
        config_->hold_drift_max_m,
        "the hold drifted %.4g mm from its standstill pose (bound %.4g mm): torque off",
        1e3 * stopping_->hold_drift_m(), 1e3 * config_->hold_drift_max_m);
    torque_off("hold drifted");
    parts_.commands.send(msg::MODE_TORQUE_OFF, out_tau_);
    return;
  }
  parts_.commands.send(msg::MODE_RUN, out_tau_, stop_drive_law());
  if (mode_ == Mode::kStopping && stopping_->phase() == StopPhase::kHolding) {
    parts_.events.raise(msg::REASON_NONE, msg::STOP_CAT2, -1, std::nan(""), std::nan(""),
                        "standstill after %.3f s, %.1f mm: holding",
                        stopping_->actual_stopping_time_s(),
                        1e3 * stopping_->actual_stopping_distance_m());
    set_mode(Mode::kHolding, "holding");
  } else if (stopping_->phase() == StopPhase::kDone) {
    parts_.events.raise(msg::REASON_NONE, msg::STOP_CAT1, -1, std::nan(""), std::nan(""),
                        "standstill after %.3f s, %.1f mm: torque off",
                        stopping_->actual_stopping_time_s(),
                        1e3 * stopping_->actual_stopping_distance_m());
    torque_off("standstill");
  }
}

std::string StopMachine::refusal_under_way() const {
  if (mode_ == Mode::kRunning || mode_ == Mode::kReady) return "nothing to reset";
  if (parts_.resumption.resuming())
    return "a reset is under way: resuming at cycle " +
           std::to_string(parts_.resumption.resume_at());
  if (parts_.resumption.resetting())
    return "a reset is under way: waiting for the drives' fault reset";
  if (mode_ == Mode::kStopping) return "a stop is under way";
  return {};
}

std::string StopMachine::refusal_cause_persists() {
  if (!parts_.states.have()) return {};
  parts_.states.load(q_, q_dot_, X_);
  // From torque off, re-entry only from standstill (the brakes hold it; a platform still moving
  // has no pose to re-enter from).
  if (mode_ == Mode::kStopped && robot_->try_kinematics_from_joints(q_, q_dot_, X_, k_measured_) ==
                                     robots::GeometryStatus::kOk) {
    const double speed =
        k_measured_.X_dot.head(std::min<Eigen::Index>(3, k_measured_.X_dot.size())).norm();
    if (speed > config_->stop1.standstill_speed) {
      char text[120];
      std::snprintf(text, sizeof text, "not at standstill: %.4f m/s (standstill below %.4f)", speed,
                    config_->stop1.standstill_speed);
      return text;
    }
  }
  parts_.states.load(q_, q_dot_, X_);
  probe_.reset();  // judged afresh: the run's own checker keeps its sequence
  if (const auto& r = probe_.check_state(parts_.states.newest().seq(), q_, q_dot_, X_); r.tripped) {
    char text[160];
    format_verdict(text, sizeof text, r.verdicts[r.first_trip]);
    return std::string("cause persists: ") + text;
  }
  return {};
}

}  // namespace pkm::supervisor
