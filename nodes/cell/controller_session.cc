#include "controller_session.h"

#include <chrono>
#include <thread>

#include "pkm/runtime/qos.h"

namespace pkm::cell {

ControllerSession::ControllerSession(std::unique_ptr<controllers::Controller> law, double dt,
                                     const sim::SensorActuatorRealism& drives,
                                     const config::FaultInjection& inject, Identity who,
                                     spdlog::logger& log)
    : cycle_(std::move(law), dt, drives),
      fault_(inject, cycle_.side().law().model()),
      buffer_(who.samples, who.robot_id),
      who_(std::move(who)),
      log_(log),
      n_(cycle_.side().law().num_actuators()),
      active_(who_.active_at_start),
      law_as_(std::string(cycle_.side().law().law()) + " as " + who_.id) {
  effort_.controller_id(who_.id);
  effort_.robot_id(who_.robot_id);
  const auto& law_ = cycle_.side().law();
  log_.info("cycle 0: law {} as '{}'", law_.law(), who_.id);
  if (const auto d = law_.diagnostics(); !d.empty()) {
    std::string names;  // what Effort.estimates holds, in order
    for (std::size_t i = 0; i < d.size() && i < msg::MAX_ESTIMATES; ++i)
      names += (i ? ", " : "") + d[i].name;
    log_.info("cycle 0: Effort.estimates: {}{}", names,
              d.size() > msg::MAX_ESTIMATES ? " (the first " + std::to_string(msg::MAX_ESTIMATES) +
                                                  " of " + std::to_string(d.size()) + ")"
                                            : "");
  }
}

void ControllerSession::setpoints_of_another_robot(int foreign) {
  if (foreign <= 0 || wrong_robot_setpoints_reported_) return;
  wrong_robot_setpoints_reported_ = true;  // a trajectory of another robot: never a reference
  log_.error("cycle {}: refusing setpoints from another robot; this controller is for {} (id {:x})",
             last_seq_ + 1, who_.robot, who_.robot_id);
}

void ControllerSession::on_resume(const msg::Resume& resume) {
  log_.info("cycle {}: the reference is re-timed from cycle {} on (segment {})", last_seq_ + 1,
            resume.resume_seq(), resume.segment());
  // Already answered a state from the resume cycle on, on the old reference (lockstep runs
  // fast): answer it again on the new one.
  if (last_seq_ >= static_cast<long long>(resume.resume_seq())) pending_ = true;
}

void ControllerSession::on_active(const msg::ActiveController& announced) {
  if (announced.robot_id() != who_.robot_id) return;
  const bool now_active = who_.id == announced.controller_id().c_str();
  if (now_active != active_)
    log_.info("cycle {}: {} from cycle {} ({})", last_seq_ + 1, now_active ? "active" : "standby",
              announced.seq(),
              announced.reason() == msg::REASON_FAILOVER ? "failover"
              : announced.reason() == msg::REASON_SWAP   ? "swap"
                                                         : "start");
  active_ = now_active;
}

void ControllerSession::on_state(const msg::JointState& incoming, Clock::time_point now) {
  plant_seen_ = true;
  last_state_ = now;
  if (incoming.robot_id() != who_.robot_id || incoming.actuator_count() != n_) {
    // A plant of another robot on our topics: never answer it (a wrong-robot effort could drive
    // the wrong machine), and say so once.
    if (!wrong_robot_reported_)
      log_.error(
          "cycle {}: refusing state from another robot (id {:x}, {} actuators); this controller "
          "is for {} (id {:x}, {} actuators)",
          incoming.seq(), incoming.robot_id(), incoming.actuator_count(), who_.robot, who_.robot_id,
          n_);
    wrong_robot_reported_ = true;
    return;
  }
  if (incoming.seq() >= static_cast<std::uint64_t>(who_.samples)) {
    plant_done_ = true;
    return;
  }
  if (static_cast<long long>(incoming.seq()) > last_seq_) {  // a new sample: compute once
    state_ = incoming;
    pending_ = true;
  } else if (static_cast<long long>(incoming.seq()) == last_seq_) {
    repeated_ = true;  // the plant re-sent the state: our effort may have been lost
  }
}

ControllerSession::Action ControllerSession::answer() noexcept {
  const bool repeated = repeated_;
  repeated_ = false;
  if (!pending_) return repeated ? Action::kRepeat : Action::kNone;  // again, not recomputed
  if (state_.seq() >= static_cast<std::uint64_t>(who_.samples)) return Action::kNone;
  const auto k = static_cast<long long>(state_.seq());
  if (fault_.crashes_at(k)) {  // a crash at a known cycle, as kill -9 would
    log_.critical("cycle {}: fault injected (CRASH): killing this process", k);
    log_.flush();
    return Action::kCrash;
  }
  if (fault_.throws_at(k)) {
    log_.critical("cycle {}: fault injected (THROW): the controller's cycle throws", k);
    return Action::kThrow;
  }
  if (const double stall_s = fault_.stall_s_at(k); stall_s > 0) {
    // The injected host stall: this thread off its CPU, the state waiting (not RT, on purpose).
    std::this_thread::sleep_for(std::chrono::duration<double>(stall_s));
    log_.warn("cycle {}: fault injected (STALL): stalled {:.1f} ms before answering", k,
              stall_s * 1e3);
  }
  if (!buffer_.has(k)) {
    if (underruns_++ % 1000 == 0)  // the setpoint is late: an event, not a crash
      log_.warn("cycle {}: setpoint {} not here yet (underrun)", k, k);
    return Action::kNone;
  }
  const std::uint32_t segment = buffer_.segment(k);
  const long long ahead = k + cycle_.horizon_cycles();  // as far as the trajectory goes
  const bool has_ahead = cycle_.horizon_cycles() > 0 && ahead < who_.samples &&
                         buffer_.has(ahead) && buffer_.segment(ahead) == segment;
  const auto start = now_ns();
  bool restarted = false;
  const bool ok = cycle_.answer(state_, buffer_.at(k), has_ahead ? &buffer_.at(ahead) : nullptr,
                                segment, fault_.corrupts_state(k), effort_, restarted);
  effort_.compute_ns(now_ns() - start);
  effort_.stamp_ns(now_ns());
  if (restarted)
    log_.info("cycle {}: the law restarts on the measured state (reference segment {})", k,
              segment);
  if (!ok && geometry_failures_++ % 1000 == 0)
    log_.error("cycle {}: forward geometry of the measured joints failed: not ready ({} so far)", k,
               geometry_failures_);
  sent_ = effort_;  // what a re-send repeats is the true effort
  if (fault_.alter(k, cycle_.side().measured(), sent_) &&
      (injected_++ < 10 || injected_ % 100 == 0))
    log_.warn("cycle {}: fault injected ({}, {} so far)", k,
              config::FaultInjection::Kind_Name(fault_.kind()), injected_);
  last_seq_ = k;
  pending_ = false;
  return Action::kNew;
}

std::optional<std::pair<msg::NodeState, std::string>> ControllerSession::progress(
    msg::NodeState current) const {
  const std::string& law = law_as_;
  const auto running = active_ ? msg::NODE_RUNNING : msg::NODE_STANDBY;
  // Starting until it holds the trajectory's first window of setpoints, then ready: the plant
  // starts the clock only when every controller is (a backlog still arriving when the clock
  // starts competes with the loop for its CPU: 90 % of the first 200 commands missed, measured).
  // Running (or standby) from its first answer.
  if (current == msg::NODE_STARTING && buffer_.holds_window(runtime::kSetpointWindow))
    return std::pair{msg::NODE_READY, law + ", holding its setpoints"};
  if ((current == msg::NODE_READY && last_seq_ >= 0) ||
      ((current == msg::NODE_RUNNING || current == msg::NODE_STANDBY) && current != running))
    return std::pair{running, law + (active_ ? ", active" : ", standby")};
  return std::nullopt;
}

bool ControllerSession::finished(Clock::time_point now) {
  if (plant_seen_ && !plant_gone_ && now - last_state_ > kPlantGone) {
    plant_gone_ = true;
    log_.warn("cycle {}: no state from the plant for {} s: ending without its end-of-run notice",
              last_seq_ + 1, kPlantGone.count());
  }
  return last_seq_ >= who_.samples - 1 || plant_done_ || plant_gone_;
}

}  // namespace pkm::cell
