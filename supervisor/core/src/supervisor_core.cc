#include "pkm/supervisor/supervisor_core.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace pkm::supervisor {
namespace {

// The verdict that made `r` a trip (a blank one if none was stored).
Verdict first_trip(const CheckResult& r) noexcept {
  return r.first_trip >= 0 ? r.verdicts[r.first_trip] : Verdict{};
}

// "effort_limit at 2: value 31.2, limit 20" into `buf` (no allocation).
void format_verdict(char* buf, std::size_t size, const Verdict& v) noexcept {
  const std::string_view name = to_string(v.check);
  if (v.actuator >= 0)
    std::snprintf(buf, size, "%.*s at %d: value %.6g, limit %.6g", static_cast<int>(name.size()),
                  name.data(), v.actuator, v.value, v.limit);
  else
    std::snprintf(buf, size, "%.*s: value %.6g, limit %.6g", static_cast<int>(name.size()),
                  name.data(), v.value, v.limit);
}

long long as_seq(std::uint64_t s) noexcept {
  return static_cast<long long>(s);
}

}  // namespace

const char* to_string(Mode m) noexcept {
  switch (m) {
    case Mode::kReady:
      return "ready";
    case Mode::kRunning:
      return "running";
    case Mode::kStopping:
      return "stopping";
    case Mode::kHolding:
      return "holding";
    case Mode::kStopped:
      return "stopped";
  }
  return "?";
}

msg::EventReason event_reason(Check check) noexcept {
  switch (check) {
    case Check::kWrongSize:
    case Check::kWrongRobot:
      return msg::REASON_WRONG_ROBOT;
    case Check::kNonFinite:
      return msg::REASON_NON_FINITE;
    case Check::kStaleSeq:
      return msg::REASON_STALE_SEQ;
    case Check::kOutOfOrderSeq:
    case Check::kFutureSeq:
      return msg::REASON_OUT_OF_ORDER_SEQ;
    case Check::kEffortLimit:
    case Check::kSustainedSaturation:
      return msg::REASON_EFFORT_LIMIT;
    case Check::kEffortRate:
      return msg::REASON_EFFORT_RATE_LIMIT;
    case Check::kJointPosition:
    case Check::kJointVelocity:
      return msg::REASON_JOINT_LIMIT;
    case Check::kWorkspace:
      return msg::REASON_WORKSPACE_LIMIT;
    case Check::kInternalForce:
    case Check::kInternalForceComponent:
      return msg::REASON_INTERNAL_FORCE;
    default:
      return msg::REASON_INTERNAL_ERROR;
  }
}

Reactions::Reactions() {
  by_check.fill(msg::STOP_CAT1);
  for (Check c : {Check::kNonFinite, Check::kWrongSize, Check::kGeometry, Check::kNoState,
                  Check::kWrongRobot})
    by_check[static_cast<int>(c)] = msg::STOP_CAT0;
  for (Check c : {Check::kStaleSeq, Check::kOutOfOrderSeq, Check::kFutureSeq, Check::kNone})
    by_check[static_cast<int>(c)] = msg::STOP_NONE;
}

SupervisorCore::SupervisorCore(const robots::ParallelRobot& robot, SupervisorConfig config,
                               SupervisorOutputs& out)
    : robot_(&robot),
      config_(std::move(config)),
      out_(&out),
      n_(robot.num_actuators()),
      checker_(robot, config_.limits, config_.dt),
      stop1_(robot, config_.dt, config_.stop1),
      stop2_(robot, config_.dt, config_.stop2),
      handover_(robot.num_actuators(), config_.swap_handover_s),
      saturation_trip_cycles_(
          std::max(1L, std::lround(config_.sustained_saturation_s / config_.dt))),
      resume_lead_cycles_(std::max(1L, std::lround(config_.resume_lead_s / config_.dt))),
      reentry_cycles_(std::max(1L, std::lround(config_.reentry_s / config_.dt))),
      summary_(std::max(1L, std::lround(0.1 / config_.dt))),
      saturation_summary_(std::max(1L, std::lround(0.1 / config_.dt))),
      silences_(std::max(1L, std::lround(1.0 / config_.dt))),
      binding_(static_cast<int>(config_.controllers.size())),
      q_(n_),
      q_dot_(n_),
      tau_(n_),
      out_tau_(n_),
      scratch_(n_),
      applied_(JointVector::Zero(n_)),
      box_min_(n_),
      box_max_(n_),
      held_(sim::TorquePdCommand::torque(JointVector::Zero(n_))),
      held_q_(n_),
      held_q_dot_(n_),
      held_effort_(n_),
      X_(robot.num_dof()),
      answered_X_(robot.num_dof()) {
  if (!(config_.sustained_saturation_s > 0) || !std::isfinite(config_.sustained_saturation_s))
    throw std::invalid_argument("sustained_saturation_s: expected a duration > 0 s");
  if (!(config_.plant_timeout_s > 0) || !std::isfinite(config_.plant_timeout_s))
    throw std::invalid_argument("plant_timeout_s: expected a duration > 0 s");
  if (!(config_.resume_lead_s > 0) || !(config_.resume_lead_s <= 5))
    throw std::invalid_argument("resume lead_s: expected a duration in (0, 5] s");
  if (!(config_.reentry_s > 0) || !(config_.reentry_s <= 60))
    throw std::invalid_argument("resume reentry_s: expected a duration in (0, 60] s");
  if (config_.deadline_cycles < 1)
    throw std::invalid_argument("effort_deadline_cycles: expected a cycle count >= 1");
  if (config_.late_effort_cycles < 0 || config_.late_effort_cycles > config_.deadline_cycles)
    throw std::invalid_argument(
        "late_effort_cycles: expected a cycle count from 0 to effort_deadline_cycles (" +
        std::to_string(config_.deadline_cycles) + ")");
  recent_.resize(static_cast<std::size_t>(config_.late_effort_cycles) + 1);
  for (const auto& id : config_.controllers) controllers_.push_back({id, msg::Effort{}});
  active_ = controller_index(config_.active);
  if (active_ < 0)
    throw std::invalid_argument("active controller '" + config_.active + "' unknown");
  if (config_.failover_after_cycles < 1 || config_.failover_after_cycles > config_.deadline_cycles)
    throw std::invalid_argument(
        "failover_after_cycles: expected a cycle count from 1 to "
        "effort_deadline_cycles");
  for (const auto& id : config_.failover) {
    if (controller_index(id) < 0)
      throw std::invalid_argument("failover: no controller '" + id + "'");
    if (id == config_.active)
      throw std::invalid_argument("failover: '" + id + "' is the active controller");
    failover_.push_back(controller_index(id));
  }
  if (!(config_.standby_wait_s > 0) || !(config_.standby_wait_s <= 60))
    throw std::invalid_argument("standby_wait_s: expected a duration in (0, 60] s");
  in_step_.assign(controllers_.size(), 1);  // the plant starts once every controller is ready
  active_record_.robot_id(config_.robot_id);
  active_record_.reason(msg::REASON_NONE);
  active_record_.controller_id(config_.active);
  command_.robot_id(config_.robot_id);
  command_.actuator_count(static_cast<std::uint16_t>(n_));
}

int SupervisorCore::controller_index(std::string_view id) const noexcept {
  for (std::size_t i = 0; i < controllers_.size(); ++i)
    if (controllers_[i].id == id) return static_cast<int>(i);
  return -1;
}

msg::NodeState SupervisorCore::node_state() const noexcept {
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

void SupervisorCore::raise(msg::EventReason reason, msg::StopCategory stop, int actuator,
                           double value, double limit, const char* format, ...) noexcept {
  event_.reason = reason;
  event_.stop = stop;
  event_.seq = static_cast<std::uint64_t>(seq());
  event_.actuator = actuator;
  event_.value = value;
  event_.limit = limit;
  va_list args;
  va_start(args, format);
  std::vsnprintf(event_.text.data(), event_.text.size(), format, args);
  va_end(args);
  out_->event(event_);
}

void SupervisorCore::set_mode(Mode mode, std::string_view why) noexcept {
  // The reference pauses where the controller stopped driving: a reset re-enters it there.
  if (mode_ == Mode::kRunning && mode != Mode::kRunning) paused_at_ = seq();
  // The watchdog's "nothing forwarded" count starts when the controller may drive again.
  if (mode == Mode::kRunning && mode_ != Mode::kRunning) last_forward_at_ = seq();
  mode_ = mode;
  out_->mode_changed(why);
}

void SupervisorCore::send(msg::CommandMode mode, const JointVector& tau, const msg::Effort* law,
                          bool saturated) noexcept {
  // The state the command answers: the newest, or (a late effort) the one its law saw.
  const RecentState* late = answered_state(law);
  command_.seq(late ? static_cast<std::uint64_t>(late->seq) : state_.seq());
  command_.state_stamp_ns(late ? late->stamp_ns : state_.stamp_ns());
  command_.mode(mode);
  const bool run = mode == msg::MODE_RUN;
  const bool pd = run && law && config_.torque_pd;
  if (pd) drive_box(tau);
  for (int i = 0; i < n_; ++i) {
    const double t = run ? tau[i] : 0.0;
    command_.tau()[i] = t;
    // The state tau answers, and (torque + PD) the law's feedback for the drives to keep
    // running over a missed command, within the box; else a pure torque command: box = tau.
    command_.q_at()[i] = late ? late->q[i] : state_.q()[i];
    command_.qdot_at()[i] = late ? late->q_dot[i] : state_.qdot()[i];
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
  command_.supervisor_stamp_ns(now_ns_);
  // A reset waiting for the drives: torque-off commands carry it (CiA 402 fault reset) until a
  // state says their fault is gone.
  std::uint16_t control = 0;
  if (resetting_ && mode == msg::MODE_TORQUE_OFF) control |= msg::COMMAND_CONTROL_FAULT_RESET;
  if (run && saturated) control |= msg::COMMAND_CONTROL_SATURATED;
  command_.control(control);
  out_->command(command_);
  answered_ = as_seq(command_.seq());
  if (run && law && mode_ == Mode::kRunning) last_forward_at_ = seq();  // the controller drove
  counts_.late_forwarded += late != nullptr;
  if (run)
    applied_ = tau;
  else
    applied_.setZero();
  // The rate limit's baseline is what the drives apply, whoever computed it.
  (void)checker_.set_last_output(applied_);
}

// The box a torque + PD command stays in, whatever the drives measure over a hold: the effort
// limits, and on a redundant robot with internal-force bounds a band ±δ about tau narrow enough
// that no effort in it breaks them. With A = I − R [4.47] at the pose of the state the command
// answers (where the checker judged tau: a late effort's own state) and f = A tau:
//   ‖A Γ‖₂ ≤ ‖f‖₂ + ‖A‖_F ‖Γ − tau‖₂ ≤ ‖f‖₂ + ‖A‖_F δ √n,
//   |(A Γ)_j| ≤ |f_j| + δ Σ_i |A_ji|,
// so δ is the largest that keeps both within their bounds (0 when tau itself is at one).
void SupervisorCore::drive_box(const JointVector& tau) noexcept {
  const auto& lim = config_.limits;
  double delta = std::numeric_limits<double>::infinity();
  if (robot_->is_redundant() && (std::isfinite(lim.internal_force_norm_max) ||
                                 std::isfinite(lim.internal_force_component_max))) {
    const JointMatrix& a = checker_.effort_internal_force_projector();
    const JointVector f = a * tau;
    if (std::isfinite(lim.internal_force_norm_max)) {
      const double gain = a.norm() * std::sqrt(static_cast<double>(n_));
      if (gain > 0) delta = std::min(delta, (lim.internal_force_norm_max - f.norm()) / gain);
    }
    if (std::isfinite(lim.internal_force_component_max))
      for (int j = 0; j < n_; ++j) {
        const double row = a.row(j).cwiseAbs().sum();
        if (row > 0)
          delta = std::min(delta, (lim.internal_force_component_max - std::abs(f[j])) / row);
      }
    if (!(delta > 0)) delta = 0.0;  // at a bound (or NaN): tau alone
  }
  for (int i = 0; i < n_; ++i) {
    box_min_[i] = std::max(-lim.effort_max[i], tau[i] - delta);
    box_max_[i] = std::min(lim.effort_max[i], tau[i] + delta);
    // tau passed the checks, so it is inside; a rounding hair outside is not a reason to move it
    box_min_[i] = std::min(box_min_[i], tau[i]);
    box_max_[i] = std::max(box_max_[i], tau[i]);
  }
}

// The fields a torque + PD command takes from an effort: finite, gains ≥ 0 (a negative or
// non-finite gain would make the drives' feedback push away from the reference).
bool SupervisorCore::drive_fields_ok(const msg::Effort& e, Verdict& v) const noexcept {
  for (int i = 0; i < n_; ++i) {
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

const SupervisorCore::RecentState* SupervisorCore::recent(long long k) const noexcept {
  if (k < 0) return nullptr;
  const RecentState& r = recent_[static_cast<std::size_t>(k) % recent_.size()];
  return r.seq == k ? &r : nullptr;
}

const SupervisorCore::RecentState* SupervisorCore::answered_state(
    const msg::Effort* law) const noexcept {
  return law && law->seq() != state_.seq() ? recent(as_seq(law->seq())) : nullptr;
}

bool SupervisorCore::late_but_usable(long long claimed) const noexcept {
  return config_.realtime && mode_ == Mode::kRunning && have_state_ && claimed > answered_ &&
         claimed < as_seq(state_.seq()) &&
         as_seq(state_.seq()) - claimed <= config_.late_effort_cycles && claimed >= resume_at_ &&
         recent(claimed) != nullptr;
}

void SupervisorCore::load_state() noexcept {
  for (int i = 0; i < n_; ++i) {
    q_[i] = state_.q()[i];
    q_dot_[i] = state_.qdot()[i];
  }
  for (int i = 0; i < X_.size(); ++i) X_[i] = state_.x()[i];
}

// A stop or a trip cancels a reset still waiting for the drives' fault reset or its resume
// cycle (a resume already announced stays announced: its reference is never driven).
void SupervisorCore::cancel_reset() noexcept {
  resetting_ = false;
  resuming_ = false;
  reset_by_.clear();  // keeps its capacity: no allocation
}

void SupervisorCore::torque_off(std::string_view why) noexcept {
  cancel_reset();
  stopping_ = nullptr;
  set_mode(Mode::kStopped, why);
}

void SupervisorCore::enter_stop(msg::StopCategory stop, std::string_view why) noexcept {
  cancel_reset();
  if (stop == msg::STOP_CAT0 || !have_state_) {
    torque_off(why);
    return;
  }
  ControlledStop* s = stop == msg::STOP_CAT2 ? &stop2_ : &stop1_;
  load_state();
  PoseVector X_dot = PoseVector::Zero(X_.size());
  if (robot_->try_kinematics_from_joints(q_, q_dot_, X_, k_measured_) ==
      robots::GeometryStatus::kOk)
    X_dot = k_measured_.X_dot;
  const auto status =
      s->start(static_cast<double>(seq()) * config_.dt, q_, q_dot_, X_, X_dot, applied_);
  if (status != StopStatus::kOk && status != StopStatus::kReferenceFault) {
    raise(msg::REASON_INTERNAL_ERROR, msg::STOP_CAT0, -1, std::nan(""), std::nan(""),
          "controlled stop could not start: torque off");
    torque_off(why);
    return;
  }
  if (stopping_ && stopping_ != s) stopping_->reset();
  stopping_ = s;
  char line[128];
  std::snprintf(line, sizeof line, "cycle %lld: category %d stop: predicted %.3f s, %.1f mm", seq(),
                s->category(), s->predicted_stopping_time_s(),
                1e3 * s->predicted_stopping_distance_m());
  out_->note(line);
  set_mode(Mode::kStopping, why);
}

void SupervisorCore::trip(const Verdict& v, msg::StopCategory stop) noexcept {
  if (stop == msg::STOP_NONE) return;  // rejections: reject_effort()
  // A hold is watched as closely as the motion: any trip during it is torque off.
  if (mode_ == Mode::kHolding) stop = msg::STOP_CAT0;
  // Once stopping or stopped, a check that persists (the platform still outside its box) is not
  // a new event every cycle: the first of each check is raised, the rest counted.
  const bool stopped_already = mode_ != Mode::kRunning && mode_ != Mode::kReady;
  const long long count = ++trips_[static_cast<int>(v.check)];
  if (stopped_already && count > 1 && stop != msg::STOP_CAT0) return;
  char text[160];
  format_verdict(text, sizeof text, v);
  raise(event_reason(v.check), stop, v.actuator, v.value, v.limit, "%s", text);
  cancel_reset();
  if (mode_ == Mode::kStopped) return;
  if (!fault_) {
    fault_ = true;
    fault_cause_ = to_string(v.check);
  }
  // A stop already under way continues, unless this trip asks for a harder one.
  if ((mode_ == Mode::kStopping || mode_ == Mode::kHolding) && stop != msg::STOP_CAT0) return;
  enter_stop(stop, fault_cause_);
}

// One record for an effort of the active controller that is not forwarded (fixed-size strings),
// so that the recording holds every one.
void SupervisorCore::record(const msg::Effort& e, std::string_view check, msg::EventReason reason,
                            int actuator, double value, double limit, long long count) noexcept {
  rejection_.seq(e.seq());
  rejection_.state_seq(have_state_ ? state_.seq() : 0);
  rejection_.stamp_ns(now_ns_);
  rejection_.effort_stamp_ns(e.stamp_ns());
  rejection_.value(value);
  rejection_.limit(limit);
  rejection_.count(static_cast<std::uint64_t>(count));
  rejection_.reason(reason);
  rejection_.actuator(static_cast<std::int16_t>(actuator));
  rejection_.controller_id(e.controller_id());
  rejection_.check(check.data());  // the names are NUL-terminated literals
  out_->rejection(rejection_);
}

// Not judged bad, but not applied: the supervisor is stopping or stopped, a second answer
// replaced it, or the state it answers never reached the supervisor. On record, no event (the
// events tell the stop; the others are transport artefacts).
void SupervisorCore::not_forwarded(const msg::Effort& e, std::string_view why,
                                   long long& count) noexcept {
  ++counts_.unforwarded;
  record(e, why, msg::REASON_NONE, -1, static_cast<double>(e.seq()), std::nan(""), ++count);
}

// A checked effort that is not forwarded: recorded; an event for the first of its check and then
// at most one per 100 ms of run time (with the count), or the stop its reaction says.
void SupervisorCore::reject_effort(const msg::Effort& e, const Verdict& v) noexcept {
  ++counts_.rejected;
  const auto d = summary_.add(v.check, seq());
  record(e, to_string(v.check), event_reason(v.check), v.actuator, v.value, v.limit, d.total);
  // The drives keep applying the last command sent: the next effort's rate, or the stop's, is
  // judged against that (a trip zeroes the checker's baseline).
  (void)checker_.set_last_output(applied_);
  // A non-finite effort of the active controller: it is lost; a healthy standby takes over
  // (this effort stays rejected, on record) instead of the stop.
  if (v.check == Check::kNonFinite && v.input == Input::kEffort && mode_ == Mode::kRunning &&
      std::strcmp(e.controller_id().c_str(), controllers_[active_].id.c_str()) == 0)
    if (const int c = healthy_standby(); c >= 0) {
      fail_over(c, "a non-finite effort");
      return;
    }
  const msg::StopCategory stop = config_.reactions.of(v.check);
  if (stop != msg::STOP_NONE) {
    summary_.mark_reported(v.check);  // the trip's event tells
    trip(v, stop);
    return;
  }
  if (!d.raise) return;
  char text[160];
  format_verdict(text, sizeof text, v);
  if (d.unreported > 1)
    raise(event_reason(v.check), stop, v.actuator, v.value, v.limit,
          "%s (rejected; %lld since the last event, %lld in all)", text,
          static_cast<long long>(d.unreported), static_cast<long long>(d.total));
  else
    raise(event_reason(v.check), stop, v.actuator, v.value, v.limit, "%s (rejected; %lld in all)",
          text, static_cast<long long>(d.total));
}

bool SupervisorCore::standby_fresher() const noexcept {
  for (std::size_t c = 0; c < controllers_.size(); ++c)
    if (static_cast<int>(c) != active_ && controllers_[c].newest.ready() &&
        as_seq(controllers_[c].newest.seq()) > last_active_effort_seq_)
      return true;
  return false;
}

int SupervisorCore::healthy_standby(long long fresher_than) const noexcept {
  if (!have_state_) return -1;
  for (const int c : failover_) {
    if (c == active_) continue;
    const msg::Effort& e = controllers_[c].newest;
    // Silent (as long as the lost controller, or longer), or warming up: not healthy.
    if (!e.ready() || e.seq() + static_cast<std::uint64_t>(config_.deadline_cycles) <= state_.seq())
      continue;
    if (as_seq(e.seq()) >= resume_at_ && e.segment() != segment_) continue;  // an old reference
    if (fresher_than >= 0 && as_seq(e.seq()) <= fresher_than) continue;
    // Lockstep: it answers every state, the one the lost controller did not too.
    if (!config_.realtime && (!in_step_[c] || e.seq() < state_.seq())) continue;
    bool finite = true;
    for (int i = 0; i < n_; ++i) finite = finite && std::isfinite(e.tau()[i]);
    if (finite) return c;
  }
  return -1;
}

const char* SupervisorCore::swap_refusal(int c) const noexcept {
  const msg::Effort& newest = controllers_[c].newest;
  // Only to a controller that answers: it must be running as a shadow, on these states.
  if (!newest.ready() ||
      (have_state_ &&
       newest.seq() + static_cast<std::uint64_t>(config_.deadline_cycles) < state_.seq()))
    return "sends no recent efforts (is it running?)";
  if (as_seq(newest.seq()) >= resume_at_ && newest.segment() != segment_)
    return "answers on a reference a reset replaced";
  if (!config_.realtime && !in_step_[c]) return "is out of step with the states (lockstep)";
  return nullptr;
}

bool SupervisorCore::standbys_answered() noexcept {
  bool all = true;
  for (std::size_t c = 0; c < controllers_.size(); ++c) {
    if (static_cast<int>(c) == active_ || !in_step_[c]) continue;
    if (controllers_[c].newest.seq() >= state_.seq()) continue;
    if (static_cast<double>(now_ns_ - state_ns_) < config_.standby_wait_s * 1e9) {
      all = false;
      continue;
    }
    in_step_[c] = 0;  // a dead or starved standby does not hold the machine
    raise(msg::REASON_DEADLINE_MISSED, msg::STOP_NONE, -1, config_.standby_wait_s,
          config_.standby_wait_s,
          "standby '%s' did not answer state %lld within %.1f s: out of step, not waited for",
          controllers_[c].id.c_str(), seq(), config_.standby_wait_s);
  }
  return all;
}

void SupervisorCore::scheduled_swap() noexcept {
  if (swap_at_ < 0 || seq() < swap_at_) return;
  const int c = swap_to_;
  swap_at_ = -1;
  swap_to_ = -1;
  if (c == active_) return;
  if (const char* refusal = swap_refusal(c)) {
    raise(msg::REASON_NO_HEALTHY_CONTROLLER, msg::STOP_NONE, -1, std::nan(""), std::nan(""),
          "swap to '%s' scheduled for this cycle not made: it %s", controllers_[c].id.c_str(),
          refusal);
    return;
  }
  raise(msg::REASON_SWAP, msg::STOP_NONE, -1, std::nan(""), std::nan(""),
        "active controller %s -> %s (scheduled by %s)", active().c_str(),
        controllers_[c].id.c_str(), swap_by_.c_str());
  make_active(c, msg::REASON_SWAP);
  set_mode(mode_, "swap");
}

const JointVector& SupervisorCore::drives_effort() noexcept {
  // Fresh (the last command answers the previous state) or not driving: the last command's tau.
  const long long age = have_state_ ? seq() - as_seq(command_.seq()) : 0;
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
  load(held_q_, state_.q());
  load(held_q_dot_, state_.qdot());
  (void)sim::drive_effort(held_, held_q_, held_q_dot_, static_cast<double>(age) * config_.dt,
                          held_effort_);
  for (int i = 0; i < n_; ++i)
    if (!std::isfinite(held_effort_[i])) return applied_;
  return held_effort_;
}

void SupervisorCore::make_active(int c, msg::EventReason reason) noexcept {
  active_ = c;
  in_step_[c] = 1;
  active_record_.seq(static_cast<std::uint64_t>(seq()));
  active_record_.reason(reason);
  active_record_.controller_id(controllers_[c].id);
  out_->active(active_record_);
  const msg::Effort& newest = controllers_[c].newest;
  // The old controller's answers, waiting or early, are not the new one's.
  pending_.reset();
  early_.reset();
  // The new controller's answer to the current state or to a later one, if it is here.
  if (have_state_ && newest.seq() == state_.seq() && answered_ != as_seq(state_.seq()))
    pending_ = newest;
  else if (have_state_ && newest.seq() > state_.seq())
    early_ = newest;
  handover_.start(drives_effort());  // bumpless: from what the drives apply
  // Its watchdog runs from now: silent for effort_deadline_cycles → the configured stop (or the
  // next standby); the old controller's DDS flags are not its own.
  last_active_effort_seq_ = as_seq(newest.seq());
  last_forward_at_ = std::max(last_forward_at_, seq());
  last_active_effort_ns_ = now_ns_;
  seen_active_effort_ = true;
  dds_flagged_ = false;
  saturated_streak_ = 0;
}

void SupervisorCore::fail_over(int c, const char* why) noexcept {
  ++counts_.failovers;
  raise(msg::REASON_FAILOVER, msg::STOP_NONE, -1, std::nan(""), std::nan(""),
        "controller '%s' lost (%s): failover to '%s'", active().c_str(), why,
        controllers_[c].id.c_str());
  in_step_[active_] = 0;  // lost: not waited for, until it answers the current state again
  make_active(c, msg::REASON_FAILOVER);
  set_mode(mode_, "failover");
}

void SupervisorCore::controller_lost(const char* why_format, long long a, long long b) noexcept {
  if (mode_ != Mode::kRunning) return;
  char why[160];
  std::snprintf(why, sizeof why, why_format, a, b);
  if (const int c = healthy_standby(); c >= 0) {
    fail_over(c, why);
    return;
  }
  const msg::StopCategory stop = config_.reactions.controller_lost;
  raise(msg::REASON_LIVELINESS_LOST, stop, -1, std::nan(""), std::nan(""),
        "controller '%s' lost: %s", active().c_str(), why);
  if (stop == msg::STOP_NONE) return;
  fault_ = true;
  fault_cause_ = kControllerLost;
  enter_stop(stop, fault_cause_);
}

bool SupervisorCore::drive_fault() const noexcept {
  return have_state_ && (state_.flags() & msg::STATE_FLAG_DRIVE_FAULT);
}

// A state that claims a seq the plant cannot have reached: beyond the end of the run, beyond
// the lockstep handshake (the plant sends state k + 1 only once command k has arrived), or, in
// realtime, beyond the plant's clock since the first state. It would make every later genuine
// state look old.
bool SupervisorCore::future_state(const msg::JointState& s, std::int64_t now_ns) const noexcept {
  const long long k = as_seq(s.seq());
  if (k < 0 || k > config_.samples) return true;
  if (k == config_.samples) return false;  // the end-of-run notice
  if (!config_.realtime) return k > answered_ + 1 + kMaxLead;
  if (first_state_seq_ < 0) return k > kMaxLead;
  const double elapsed = static_cast<double>(now_ns - first_state_ns_) * 1e-9 / config_.dt;
  // 1 % for clock-rate differences between hosts.
  return static_cast<double>(k - first_state_seq_) > 1.01 * std::max(0.0, elapsed) + kMaxLead;
}

void SupervisorCore::on_state(const msg::JointState& s, std::int64_t now_ns) noexcept {
  now_ns_ = now_ns;
  if (s.robot_id() != config_.robot_id) return;  // another cell's plant
  last_state_ns_ = now_ns;                       // the plant is alive
  if (have_state_ && s.seq() == state_.seq()) {
    repeated_state_ = true;  // lockstep: the plant re-sent it, our command may be lost
    return;
  }
  if (have_state_ && s.seq() < state_.seq()) return;  // late (best-effort transport)
  if (future_state(s, now_ns)) {
    ++counts_.future_states;
    const auto d = summary_.add(Check::kFutureSeq, seq());
    if (d.raise)
      raise(msg::REASON_OUT_OF_ORDER_SEQ, msg::STOP_NONE, -1, static_cast<double>(s.seq()),
            static_cast<double>(answered_ + 1 + kMaxLead),
            "a state claims seq %llu, beyond what the plant can have reached: ignored (%lld in "
            "all)",
            static_cast<unsigned long long>(s.seq()), static_cast<long long>(d.total));
    return;
  }
  if (first_state_seq_ < 0) {
    first_state_seq_ = as_seq(s.seq());
    first_state_ns_ = now_ns;
  }
  state_ = s;
  state_ns_ = now_ns;
  have_state_ = true;
  new_state_ = true;
  if (s.seq() >= 1) binding_.start();  // the clocked run: a second writer is foreign from now on
  RecentState& r = recent_[s.seq() % recent_.size()];
  r.seq = as_seq(s.seq());
  r.stamp_ns = s.stamp_ns();
  for (int i = 0; i < n_; ++i) r.q[i] = s.q()[i], r.q_dot[i] = s.qdot()[i];
  for (int i = 0; i < X_.size(); ++i) r.x[i] = s.x()[i];
  // An effort not commanded yet: realtime still forwards it, late, within its bound; else it
  // was never commanded.
  if (pending_ && !late_but_usable(as_seq(pending_->seq()))) {
    not_forwarded(*pending_, "superseded", counts_.superseded);
    pending_.reset();
  }
  if (early_ && early_->seq() == state_.seq()) {
    if (pending_) not_forwarded(*pending_, "superseded", counts_.superseded);
    pending_ = early_;
  }
  if (early_ && early_->seq() < state_.seq())
    not_forwarded(*early_, "state_not_seen", counts_.state_not_seen);
  if (early_ && early_->seq() <= state_.seq()) early_.reset();
}

// An effort under controller c's id that is not its own: refused, on record as `check`, an event
// at most every 100 ms. `what` names the source (a writer, an identity): `got`, not `own`.
void SupervisorCore::refuse_foreign(const msg::Effort& e, const char* check, const char* what,
                                    std::uint64_t got, std::uint64_t own) noexcept {
  ++counts_.foreign;
  record(e, check, msg::REASON_FOREIGN_WRITER, -1, std::nan(""), std::nan(""), counts_.foreign);
  if (foreign_event_at_ >= 0 && seq() - foreign_event_at_ < std::lround(0.1 / config_.dt)) return;
  foreign_event_at_ = seq();
  raise(msg::REASON_FOREIGN_WRITER, msg::STOP_NONE, -1, std::nan(""), std::nan(""),
        "an effort under '%s' from %s %llx, not its own (%llx): refused (%lld in all)",
        e.controller_id().c_str(), what, static_cast<unsigned long long>(got),
        static_cast<unsigned long long>(own), counts_.foreign);
}

void SupervisorCore::refuse_start(const msg::Effort& e, int c) noexcept {
  ++counts_.foreign;
  record(e, kWriterConflict.data(), msg::REASON_FOREIGN_WRITER, -1, std::nan(""), std::nan(""),
         counts_.foreign);
  if (start_refused_) return;
  start_refused_ = true;
  const auto& k = binding_.conflict();
  raise(msg::REASON_FOREIGN_WRITER, msg::STOP_CAT0, -1, std::nan(""), std::nan(""),
        "two writers under '%s' at the start (%016llx, %016llx): the cell does not start",
        controllers_[c].id.c_str(), static_cast<unsigned long long>(k.first),
        static_cast<unsigned long long>(k.second));
  fault_ = true;
  fault_cause_ = kWriterConflict;
  torque_off("two writers for one controller id");
}

// Controller c's newest effort (for a swap or a failover) is `effort` if it is newer; a standby
// out of step in lockstep that answers the current state is in step again. True when `effort`
// is a re-sent answer: the controller answers a state the plant re-sent (lockstep recovery, the
// start handshake) with the effort it already sent for it.
bool SupervisorCore::keep_newest(int c, const msg::Effort& effort) noexcept {
  msg::Effort& prev = controllers_[c].newest;
  const bool resent = prev.ready() && effort.ready() && effort.seq() == prev.seq() &&
                      effort.segment() == prev.segment();
  if (!prev.ready() || effort.seq() >= prev.seq()) prev = effort;
  if (!config_.realtime && !in_step_[c] && c != active_ && have_state_ &&
      effort.seq() >= state_.seq()) {
    in_step_[c] = 1;
    raise(msg::REASON_NONE, msg::STOP_NONE, -1, std::nan(""), std::nan(""),
          "standby '%s' answers the current state again: in step", controllers_[c].id.c_str());
  }
  return resent;
}

// [issue 26] Before anything of an effort is looked at: is it from its id's own identity (DDS
// Security: whoever else is bound or gone), and from the writer bound to its id? Refused (on
// record) when not. Writer 0: not known, not checked (tests of the rest).
bool SupervisorCore::from_its_own_writer(const msg::Effort& effort, int index, std::uint64_t writer,
                                         std::uint64_t writer_key) noexcept {
  if (writer == 0 || index < 0) return true;
  if (index < static_cast<int>(config_.controller_keys.size()) &&
      config_.controller_keys[index] != 0 && writer_key != config_.controller_keys[index]) {
    refuse_foreign(effort, "foreign_identity", "identity", writer_key,
                   config_.controller_keys[index]);
    return false;
  }
  if (binding_.on_effort(index, writer) == WriterBinding::Verdict::kBound) return true;
  if (binding_.conflict().controller == index)
    refuse_start(effort, index);
  else
    refuse_foreign(effort, "foreign_writer", "writer", writer, binding_.writer_of(index));
  return false;
}

void SupervisorCore::on_effort(const msg::Effort& effort, std::int64_t now_ns, std::uint64_t writer,
                               std::uint64_t writer_key) noexcept {
  now_ns_ = now_ns;
  const int index = controller_index(effort.controller_id().c_str());  // −1: not the graph's
  if (!from_its_own_writer(effort, index, writer, writer_key)) return;
  const bool from_active = index == active_;  // the graph's ids are unique
  // An effort for another robot, or of another size, answers no state of ours: never kept for
  // a swap, and from the active controller a trip (default category 0).
  if (effort.robot_id() != config_.robot_id || effort.actuator_count() != n_) {
    if (from_active)
      reject_effort(effort, {Check::kWrongRobot, -1, static_cast<double>(effort.actuator_count()),
                             static_cast<double>(n_), true, Input::kEffort});
    return;
  }
  const long long claimed = as_seq(effort.seq());
  // From the future: further ahead than the plant can be (a genuine answer leads our copy of
  // the state by a state or two). Rejected, recorded; it never moves the watchdog nor makes a
  // silent shadow look fresh for a swap.
  const long long newest = have_state_ ? as_seq(state_.seq()) : -1;
  const bool future = claimed > newest + kMaxLead || claimed < 0;
  const bool resent = index >= 0 && !future && keep_newest(index, effort);
  if (!from_active) {
    ++counts_.shadows;  // a shadow controller: recorded by the logger, never forwarded
    return;
  }
  // From the resume cycle on, only an answer computed on the re-timed reference drives: one on
  // the reference the resume replaced is no answer (nor for the watchdog). A controller that
  // learnt of the resume late answers the state again.
  const bool on_reference = claimed < resume_at_ || effort.segment() == segment_;
  if (effort.ready() && !future && on_reference) {
    // The watchdog counts answers: a controller that only says "not ready" (its kinematics
    // failed, …) is as lost as a silent one.
    last_active_effort_ns_ = now_ns;
    last_active_effort_seq_ = std::max(last_active_effort_seq_, claimed);
    dds_flagged_ = false;
    // Cycle 0 is the plant's start handshake (it waits for command 0, then starts its clock):
    // the watchdog runs from the first effort of the clocked run.
    if (claimed >= 1) seen_active_effort_ = true;
  }
  file_active_effort(effort, claimed, newest, future, on_reference, resent);
}

// Where an effort of the active controller goes: rejected or recorded (future, old reference,
// not ready, repeated, stale, late beyond its bound), kept for this state's command (or the
// next state's, early), or forwarded late within its bound.
void SupervisorCore::file_active_effort(const msg::Effort& effort, long long claimed,
                                        long long newest, bool future, bool on_reference,
                                        bool resent) noexcept {
  if (future) {
    reject_effort(effort, {Check::kFutureSeq, -1, static_cast<double>(claimed),
                           static_cast<double>(newest + kMaxLead), true, Input::kSeq});
  } else if (!on_reference) {
    record(effort, "old_reference", msg::REASON_NONE, -1, static_cast<double>(effort.segment()),
           static_cast<double>(segment_), ++counts_.old_reference);
  } else if (!effort.ready()) {  // warming up (no setpoint yet): never forwarded, on record
    record(effort, "not_ready", msg::REASON_NONE, -1, static_cast<double>(claimed), std::nan(""),
           ++counts_.not_ready);
  } else if (claimed <= answered_ && resent) {
    // Nothing wrong: that state has its command. On record, no event.
    record(effort, "repeated_seq", msg::REASON_STALE_SEQ, -1, static_cast<double>(claimed),
           static_cast<double>(answered_ + 1), ++counts_.repeats);
  } else if (have_state_ && claimed == as_seq(state_.seq()) && claimed != answered_) {
    if (pending_) not_forwarded(*pending_, "superseded", counts_.superseded);
    pending_ = effort;
  } else if (!have_state_ || claimed > as_seq(state_.seq())) {
    if (early_) not_forwarded(*early_, "superseded", counts_.superseded);
    early_ = effort;  // the controller was faster than our copy of the state
  } else if (claimed <= answered_ && claimed < resume_at_) {
    // Answered during the stop a reset ended: the stop commanded that state.
    not_forwarded(effort, to_string(Mode::kStopped),
                  counts_.while_stopped[static_cast<int>(Mode::kStopped)]);
  } else if (claimed <= answered_ && mode_ != Mode::kRunning) {
    // Stopping, holding or stopped: the stop answered that state without the controller.
    not_forwarded(effort, to_string(mode_), counts_.while_stopped[static_cast<int>(mode_)]);
  } else if (claimed == answered_) {
    // A second, different answer to the state just answered: too late to apply.
    reject_effort(effort, {Check::kStaleSeq, -1, static_cast<double>(claimed),
                           static_cast<double>(answered_ + 1), true, Input::kSeq});
  } else if (late_but_usable(claimed)) {
    // Realtime, late but within its bound: the next command, for its own state — unless a newer
    // one waits already.
    if (pending_ && as_seq(pending_->seq()) > claimed) {
      not_forwarded(effort, "superseded", counts_.superseded);
    } else {
      if (pending_) not_forwarded(*pending_, "superseded", counts_.superseded);
      pending_ = effort;
    }
  } else {
    // Late or out of order: the checker classifies it (recorded, never applied).
    for (int i = 0; i < n_; ++i) tau_[i] = effort.tau()[i];
    const auto& r = checker_.check_effort(effort.seq(), tau_, scratch_);
    // Judged, not applied: the rate baseline stays what the drives apply.
    (void)checker_.set_last_output(applied_);
    if (r.tripped)
      reject_effort(effort, first_trip(r));
    else  // newer than the checker's last state (states not stepped yet), older than ours
      reject_effort(effort,
                    {Check::kStaleSeq, -1, static_cast<double>(claimed),
                     static_cast<double>(std::max(answered_ + 1, newest - late_allowance())), true,
                     Input::kSeq});
  }
}

// An accepted reset (the drives' fault, if any, left): the reference is re-timed from the
// measured pose, and the controller drives again from the resume cycle on.
void SupervisorCore::begin_resume() noexcept {
  resetting_ = false;
  resuming_ = true;
  ++segment_;
  resume_at_ = seq() + resume_lead_cycles_;
  const long long pause = paused_at_ >= 0 ? std::min(paused_at_, seq()) : seq();
  resume_.robot_id(config_.robot_id);
  resume_.segment(segment_);
  resume_.pause_seq(static_cast<std::uint64_t>(pause));
  resume_.resume_seq(static_cast<std::uint64_t>(resume_at_));
  resume_.reentry_cycles(static_cast<std::uint64_t>(reentry_cycles_));
  resume_.pose_count(state_.pose_count());
  resume_.x_from(state_.x());
  out_->resume(resume_);
  raise(msg::REASON_RESET, msg::STOP_NONE, -1, std::nan(""), std::nan(""),
        "reset by %.*s: the reference re-enters from the held pose at cycle %lld (paused at "
        "%lld, segment %u)",
        static_cast<int>(reset_by_.size()), reset_by_.data(), resume_at_, pause,
        static_cast<unsigned>(segment_));
}

// The resume cycle: the controller drives again.
void SupervisorCore::complete_reset() noexcept {
  // From a hold (power on) the controller takes over bumplessly from the holding effort; from
  // torque off it starts with its own (a hand-over from zero would let the robot sag).
  if (mode_ == Mode::kHolding) handover_.start(applied_);
  if (stopping_) stopping_->reset();
  stopping_ = nullptr;
  checker_.reset();
  // The rate limit holds across the reset: its baseline is what the drives apply (the holding
  // effort, or zero after torque off: torque comes back as a ramp).
  (void)checker_.set_last_output(applied_);
  trips_.fill(0);
  fault_ = false;
  fault_cause_ = {};
  resuming_ = false;
  saturated_streak_ = 0;
  raise(msg::REASON_RESUMED, msg::STOP_NONE, -1, std::nan(""), std::nan(""),
        "reset by %.*s: running (segment %u)", static_cast<int>(reset_by_.size()), reset_by_.data(),
        static_cast<unsigned>(segment_));
  reset_by_.clear();
  set_mode(Mode::kRunning, "reset");
}

// The realtime watchdog, in the plant's cycles: a standby that answers takes over after
// failover_after_cycles unanswered states; silent for deadline_cycles, or none of its efforts
// forwarded for as long, the controller is lost.
void SupervisorCore::realtime_watchdog(const SupervisorLink& link) noexcept {
  const long long silent = as_seq(state_.seq()) - last_active_effort_seq_;
  if (controllers_.size() > 1) silences_.observe(seq(), silent, standby_fresher());
  int standby = -1;
  if (!failover_.empty() && silent >= config_.failover_after_cycles &&
      silent < config_.deadline_cycles &&
      (standby = healthy_standby(last_active_effort_seq_)) >= 0) {
    char why[96];
    std::snprintf(why, sizeof why, "no effort for %lld cycles, a standby answers", silent);
    fail_over(standby, why);
  } else if (silent >= config_.deadline_cycles)
    controller_lost(link.liveliness_lost > 0
                        ? "liveliness lost, no effort for %lld cycles (deadline %lld)"
                    : dds_flagged_ ? "deadline missed, no effort for %lld cycles (deadline %lld)"
                                   : "no effort for %lld cycles (deadline %lld)",
                    silent, config_.deadline_cycles);
  else if (const long long unusable = as_seq(state_.seq()) - last_forward_at_;
           unusable >= config_.deadline_cycles)
    controller_lost(
        "none of its efforts forwarded for %lld cycles (its newest answers a "
        "state %lld cycles old)",
        unusable, silent);
}

bool SupervisorCore::step(const SupervisorLink& link) noexcept {
  now_ns_ = link.now_ns;
  const bool new_state = new_state_, repeated_state = repeated_state_;
  new_state_ = repeated_state_ = false;
  // The watchdog runs once the active controller has answered (swap: once the new one has).
  // Realtime decides in the plant's cycles: a stall of the whole host (the plant's clock
  // included) is no controller loss, and a lease lapses on a starved host too. Lockstep has no
  // clock: a lost liveliness or deadline confirmed by as long a silence.
  dds_flagged_ = dds_flagged_ || link.deadline_missed > 0 || link.liveliness_lost > 0;
  if (mode_ == Mode::kRunning && seen_active_effort_ && have_state_) {
    if (config_.realtime)
      realtime_watchdog(link);
    else if (dds_flagged_ && static_cast<double>(now_ns_ - last_active_effort_ns_) >=
                                 config_.deadline_cycles * config_.dt * 1e9) {
      controller_lost("liveliness lost, no effort for %lld periods (deadline %lld)",
                      config_.deadline_cycles, config_.deadline_cycles);
    }
  }
  if (!have_state_) return true;
  if (const double silent_s = static_cast<double>(now_ns_ - last_state_ns_) * 1e-9;
      !done() && silent_s > config_.plant_timeout_s) {
    raise(msg::REASON_LIVELINESS_LOST, msg::STOP_CAT0, -1, silent_s, config_.plant_timeout_s,
          "plant lost: no state for %.1f s (bound %.1f s) after cycle %lld; the run is over",
          silent_s, config_.plant_timeout_s, seq());
    fault_ = true;
    fault_cause_ = kPlantLost;
    plant_lost_ = true;
    torque_off("plant lost");
    return false;
  }
  // The plant's end-of-run notice (seq = samples, also after a fault of its own): no cycle to
  // command, nothing to check.
  if (done()) return false;
  if (repeated_state && answered_ == as_seq(state_.seq())) {
    // Lockstep recovery: the same command again, not recomputed — unless torque went off since
    // it was sent (a stop the plant has not seen yet must not be overtaken by its re-send).
    if (mode_ == Mode::kStopped && command_.mode() == msg::MODE_RUN)
      send(msg::MODE_TORQUE_OFF, out_tau_);
    else
      out_->command(command_);
    return true;
  }
  if (new_state && drive_fault()) {
    // The supervisor learns of it from the state: stopped, latched, until a reset.
    if (!fault_ || fault_cause_ != kDriveFault) {
      raise(msg::REASON_COMMAND_TIMEOUT, msg::STOP_CAT0, -1, std::nan(""), std::nan(""),
            "the drives removed torque (their watchdog): stopped until a reset");
      fault_ = true;
      fault_cause_ = kDriveFault;
      torque_off("drive fault");
    }
  } else if (new_state && resetting_) {
    begin_resume();  // the drives left their fault
  }
  // The resume cycle (before this state's checks: the reset starts the checker afresh).
  if (new_state && resuming_ && seq() >= resume_at_) complete_reset();
  if (new_state) {
    load_state();
    const auto& r = checker_.check_state(state_.seq(), q_, q_dot_, X_);
    if (r.tripped) (void)checker_.set_last_output(applied_);  // the drives still apply it
    if (r.tripped && !r.rejected && r.first_trip >= 0) {
      const auto& v = r.verdicts[r.first_trip];
      trip(v, config_.reactions.of(v.check));
    }
    if (mode_ == Mode::kReady) set_mode(Mode::kRunning, "");
    scheduled_swap();
  }
  if (start_waits_for_writers(link)) return true;
  if (answered_ != as_seq(state_.seq())) command_cycle();
  return true;
}

// [issue 26] The start (command 0: the plant's clock waits for it) waits until every matched
// effort writer has spoken, so that two writers under one id meet at the gate — the cell does not
// start — and not in the clocked run. Bounded: a writer that never speaks does not hold the cell
// for more than kWriterGateS. Only where writers are known (the node passes them).
bool SupervisorCore::start_waits_for_writers(const SupervisorLink& link) const noexcept {
  constexpr double kWriterGateS = 2.0;
  if (binding_.started() || as_seq(state_.seq()) != 0 || binding_.writers_seen() == 0) return false;
  const double waited_s = static_cast<double>(now_ns_ - first_state_ns_) * 1e-9;
  return binding_.writers_seen() < link.effort_writers && waited_s < kWriterGateS;
}

// The checks of the pending effort (tau_ → out_tau_) at the pose of the state its command answers
// (send()): a late effort's own, not the newest — the internal force (I − R)Γ moves with R at the
// pose [4.47], and the drive box is built on the projector it was judged with.
const CheckResult& SupervisorCore::check_pending() noexcept {
  const auto allowance = static_cast<std::uint64_t>(late_allowance());
  const RecentState* late = answered_state(&*pending_);
  if (!late) return checker_.check_effort(pending_->seq(), tau_, out_tau_, allowance);
  for (int i = 0; i < answered_X_.size(); ++i) answered_X_[i] = late->x[i];
  return checker_.check_effort_at(answered_X_, pending_->seq(), tau_, out_tau_, allowance);
}

// This state's command, by mode.
void SupervisorCore::command_cycle() noexcept {
  if (mode_ == Mode::kReady) return;
  if (mode_ == Mode::kRunning) {
    if (!pending_) return;                                  // waiting for the active controller
    if (!config_.realtime && !standbys_answered()) return;  // … and the standbys (lockstep)
    if (Verdict v; config_.torque_pd && !drive_fields_ok(*pending_, v)) {
      const msg::Effort rejected = *pending_;
      pending_.reset();
      saturated_streak_ = 0;
      reject_effort(rejected, v);
      // Rejected, no stop: the plant holds its last — unless a standby took over and answers.
      if (mode_ == Mode::kRunning) {
        if (pending_) command_cycle();
        return;
      }
    }
  }
  if (mode_ == Mode::kRunning) {
    for (int i = 0; i < n_; ++i) tau_[i] = pending_->tau()[i];
    const long long k = as_seq(pending_->seq());  // the state it answers (late: an older one)
    // [bumpless transfer] after a swap, dt since the previous forwarded effort (a missed cycle
    // decays too); without one, the offset is zero and the effort passes unchanged.
    handover_.apply(static_cast<double>(handed_at_ >= 0 ? k - handed_at_ : 1) * config_.dt, tau_);
    handed_at_ = k;
    const auto& r = check_pending();
    if (r.tripped) {
      const msg::Effort rejected = *pending_;
      pending_.reset();
      saturated_streak_ = 0;
      reject_effort(rejected, first_trip(r));
      // Rejected, no stop: the plant holds its last — unless a standby took over (a non-finite
      // effort) and answers this state: its effort is this state's command.
      if (mode_ == Mode::kRunning) {
        if (pending_) command_cycle();
        return;
      }
      // tripped into a stop: this cycle's command comes from the stop
    } else {
      const msg::Effort law = *pending_;  // fixed-size: its gains and reference go with tau
      pending_.reset();
      if (r.count > 0) {  // saturated: recorded; sustained, a trip
        const Verdict& v = r.verdicts[0];
        ++counts_.saturated;
        const auto d = saturation_summary_.add(v.check, k);
        if (d.raise) {
          char text[160];
          format_verdict(text, sizeof text, v);
          raise(event_reason(v.check), msg::STOP_NONE, v.actuator, v.value, v.limit,
                "%s (saturated; %lld in all)", text, static_cast<long long>(d.total));
        }
        if (++saturated_streak_ >= saturation_trip_cycles_) {
          // A controller asking for more than the drives may give is not tracking: the stop
          // its reaction says (default category 1) commands from this cycle on.
          saturated_streak_ = 0;
          trip({Check::kSustainedSaturation, v.actuator,
                static_cast<double>(saturation_trip_cycles_) * config_.dt,
                config_.sustained_saturation_s, true, Input::kEffort},
               config_.reactions.of(Check::kSustainedSaturation));
        }
      } else {
        saturated_streak_ = 0;
      }
      if (mode_ == Mode::kRunning) {
        send(msg::MODE_RUN, out_tau_, &law, r.count > 0);
        return;
      }
    }
  }
  if (pending_)  // the stop commands, not the controller
    not_forwarded(*pending_, to_string(mode_), counts_.while_stopped[static_cast<int>(mode_)]);
  pending_.reset();
  if (mode_ == Mode::kStopped) {
    send(msg::MODE_TORQUE_OFF, out_tau_);
    return;
  }
  run_stop();
}

// A cycle of a controlled stop or hold.
void SupervisorCore::run_stop() noexcept {
  load_state();
  const double t = static_cast<double>(seq()) * config_.dt;
  const auto status = stopping_->step(t, q_, q_dot_, out_tau_);
  if (status != StopStatus::kOk || stopping_->overdue(t)) {
    raise(msg::REASON_INTERNAL_ERROR, msg::STOP_CAT0, -1, std::nan(""), std::nan(""),
          "controlled stop failed: torque off");
    torque_off("controlled stop failed");
    send(msg::MODE_TORQUE_OFF, out_tau_);
    return;
  }
  // A stop's or hold's effort passes the same checks as a controller's (effort and rate limits,
  // internal force, finite; saturated where the graph says so). One it cannot make within them
  // is no safe stop: torque off (category 0).
  tau_ = out_tau_;
  if (const auto& r = checker_.check_effort(state_.seq(), tau_, out_tau_); r.tripped) {
    const Verdict v = first_trip(r);
    char text[160];
    format_verdict(text, sizeof text, v);
    raise(event_reason(v.check), msg::STOP_CAT0, v.actuator, v.value, v.limit,
          "the %s effort fails %s: torque off", to_string(mode_), text);
    torque_off("stop effort out of limits");
    send(msg::MODE_TORQUE_OFF, out_tau_);
    return;
  }
  if (mode_ == Mode::kHolding && stopping_->hold_drift_m() > config_.hold_drift_max_m) {
    raise(msg::REASON_WORKSPACE_LIMIT, msg::STOP_CAT0, -1, stopping_->hold_drift_m(),
          config_.hold_drift_max_m,
          "the hold drifted %.4g mm from its standstill pose (bound %.4g mm): torque off",
          1e3 * stopping_->hold_drift_m(), 1e3 * config_.hold_drift_max_m);
    torque_off("hold drifted");
    send(msg::MODE_TORQUE_OFF, out_tau_);
    return;
  }
  // Torque + PD: the stop's own feedback and its profile's reference (exact to its end), so that
  // over a missed command the drives keep braking along the profile and hold where it ends
  // rather than hold a braking torque past standstill; the same box checks as a controller's.
  const msg::Effort* law = nullptr;
  if (config_.torque_pd && stopping_->drive_law(config_.reference_horizon_s, stop_law_)) {
    stop_effort_.seq(state_.seq());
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
    if (Verdict v; drive_fields_ok(stop_effort_, v)) law = &stop_effort_;  // else pure torque
  }
  send(msg::MODE_RUN, out_tau_, law);
  if (mode_ == Mode::kStopping && stopping_->phase() == StopPhase::kHolding) {
    raise(msg::REASON_NONE, msg::STOP_CAT2, -1, std::nan(""), std::nan(""),
          "standstill after %.3f s, %.1f mm: holding", stopping_->actual_stopping_time_s(),
          1e3 * stopping_->actual_stopping_distance_m());
    set_mode(Mode::kHolding, "holding");
  } else if (stopping_->phase() == StopPhase::kDone) {
    raise(msg::REASON_NONE, msg::STOP_CAT1, -1, std::nan(""), std::nan(""),
          "standstill after %.3f s, %.1f mm: torque off", stopping_->actual_stopping_time_s(),
          1e3 * stopping_->actual_stopping_distance_m());
    torque_off("standstill");
  }
}

// Why a reset must be refused now (empty: it may go ahead).
std::string SupervisorCore::reset_refusal(const SupervisorLink& link) {
  if (mode_ == Mode::kRunning || mode_ == Mode::kReady) return "nothing to reset";
  if (resuming_) return "a reset is under way: resuming at cycle " + std::to_string(resume_at_);
  if (resetting_) return "a reset is under way: waiting for the drives' fault reset";
  if (mode_ == Mode::kStopping) return "a stop is under way";
  if (const auto& k = binding_.conflict(); k.controller >= 0)
    return "two writers under controller id '" + controllers_[k.controller].id +
           "': one of them must go first";
  // From torque off, re-entry only from standstill (the brakes hold it; a platform still moving
  // has no pose to re-enter from).
  if (mode_ == Mode::kStopped && have_state_) {
    load_state();
    if (robot_->try_kinematics_from_joints(q_, q_dot_, X_, k_measured_) ==
            robots::GeometryStatus::kOk &&
        k_measured_.X_dot.head(std::min<Eigen::Index>(3, k_measured_.X_dot.size())).norm() >
            config_.stop1.standstill_speed) {
      char text[120];
      std::snprintf(
          text, sizeof text, "not at standstill: %.4f m/s (standstill below %.4f)",
          k_measured_.X_dot.head(std::min<Eigen::Index>(3, k_measured_.X_dot.size())).norm(),
          config_.stop1.standstill_speed);
      return text;
    }
  }
  if (have_state_) {
    load_state();
    LimitChecker probe(*robot_, checker_.limits(), config_.dt);
    const auto& r = probe.check_state(state_.seq(), q_, q_dot_, X_);
    if (r.tripped) {
      char text[160];
      format_verdict(text, sizeof text, r.verdicts[r.first_trip]);
      return std::string("cause persists: ") + text;
    }
  }
  if (link.effort_writers == 0) return "cause persists: no controller publishes efforts";
  if (config_.realtime && have_state_ &&
      as_seq(state_.seq()) - last_active_effort_seq_ > config_.deadline_cycles)
    return "cause persists: no recent effort from '" + active() + "'";
  return {};
}

SupervisorCore::Reply SupervisorCore::request(msg::RequestVerb verb, std::string_view arg,
                                              std::string_view client, const SupervisorLink& link,
                                              std::uint64_t at_seq) {
  now_ns_ = link.now_ns;
  switch (verb) {
    case msg::VERB_STOP: {
      // Exactly "0", "1" or "2" (empty: 1); anything else stops nothing.
      const int c = arg.empty()                                         ? 1
                    : arg.size() == 1 && arg[0] >= '0' && arg[0] <= '2' ? arg[0] - '0'
                                                                        : -1;
      if (c < 0) return {false, "stop category must be 0, 1 or 2, not '" + std::string(arg) + "'"};
      const msg::StopCategory stop = c == 0   ? msg::STOP_CAT0
                                     : c == 1 ? msg::STOP_CAT1
                                              : msg::STOP_CAT2;
      raise(msg::REASON_OPERATOR_STOP, stop, -1, std::nan(""), std::nan(""),
            "operator stop, category %d (%.*s)", c, static_cast<int>(client.size()), client.data());
      if (mode_ == Mode::kStopped) {
        cancel_reset();  // a reset waiting for the drives is called off
        return {true, "already stopped"};
      }
      enter_stop(stop, "operator stop");
      return {true, "category " + std::to_string(c) + " stop: " + to_string(mode_)};
    }
    case msg::VERB_RESET: {
      if (std::string refusal = reset_refusal(link); !refusal.empty()) return {false, refusal};
      reset_by_ = std::string(client);
      if (drive_fault()) {
        // The drives' latched fault first (CiA 402 fault reset): torque-off commands carry the
        // reset until a state says the fault is gone; then the resume, from that cycle.
        resetting_ = true;
        return {true, "resetting the drives' fault, then resuming"};
      }
      begin_resume();
      return {true, "resuming at cycle " + std::to_string(resume_at_)};
    }
    case msg::VERB_SWAP: {
      const int c = controller_index(arg);
      if (c < 0) return {false, "no controller '" + std::string(arg) + "' in the graph"};
      if (at_seq > 0) {
        // At a cycle ahead: checked again then (the same checks), repeatable in lockstep.
        const auto at = static_cast<long long>(at_seq);
        if (have_state_ && at <= seq())
          return {false, "cycle " + std::to_string(at) + " has passed (the plant is at cycle " +
                             std::to_string(seq()) + ")"};
        if (at >= config_.samples)
          return {false, "cycle " + std::to_string(at) + " is past the run's end (" +
                             std::to_string(config_.samples) + " cycles)"};
        std::string replaced = swap_at_ >= 0
                                   ? " (replaces the swap to '" + controllers_[swap_to_].id +
                                         "' at cycle " + std::to_string(swap_at_) + ")"
                                   : "";
        swap_to_ = c;
        swap_at_ = at;
        swap_by_ = std::string(client);
        return {true,
                "swap to '" + controllers_[c].id + "' at cycle " + std::to_string(at) + replaced};
      }
      if (c == active_) return {true, "active=" + active() + " already"};
      if (const char* refusal = swap_refusal(c)) {
        std::string why = "controller '" + std::string(arg) + "' " + refusal;
        if (const auto& e = controllers_[c].newest;
            std::string_view(refusal).find("reset") != std::string_view::npos)
          why += " (segment " + std::to_string(e.segment()) + ", not " + std::to_string(segment_) +
                 ")";
        return {false, why};
      }
      raise(msg::REASON_SWAP, msg::STOP_NONE, -1, std::nan(""), std::nan(""),
            "active controller %s -> %s", active().c_str(), controllers_[c].id.c_str());
      make_active(c, msg::REASON_SWAP);
      set_mode(mode_, "swap");
      return {true, "active=" + active()};
    }
    default:
      return {false, "the supervisor takes stop, reset, swap and status"};
  }
}

void SupervisorCore::finish() noexcept {
  // Rejections since each check's last event: one closing event each, so that the events
  // account for every rejection (the rejection records hold each one).
  for (int i = 0; i < RejectionSummary::kChecks; ++i) {
    const auto check = RejectionSummary::check_at(i);
    if (const auto left = summary_.unreported(check); left > 0) {
      raise(event_reason(check), msg::STOP_NONE, -1, std::nan(""), std::nan(""),
            "%s: %lld rejected since the last event (%lld in all)", to_string(check).data(),
            static_cast<long long>(left), static_cast<long long>(summary_.total(check)));
      summary_.mark_reported(check);
    }
  }
  silences_.close();
  if (mode_ == Mode::kRunning || mode_ == Mode::kReady) mode_ = Mode::kStopped;
  out_->mode_changed("end of run");
}

}  // namespace pkm::supervisor
