#include "pkm/supervisor/supervisor_core.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace pkm::supervisor {
namespace {

// The configuration's timing fields, before any part is built from them.
SupervisorConfig validated(SupervisorConfig c) {
  auto require = [](const DurationSetting& setting, double value, std::string_view prefix = "") {
    if (!setting.accepts(value))
      throw std::invalid_argument(std::string(prefix) + std::string(setting.name) + ": " +
                                  setting.expected());
  };
  require(kSaturationTripAfter, c.sustained_saturation_s);
  require(kPlantTimeout, c.plant_timeout_s);
  require(kResumeLead, c.resume_lead_s, "resume ");
  require(kReentry, c.reentry_s, "resume ");
  if (c.deadline_cycles < 1)
    throw std::invalid_argument("effort_deadline_cycles: expected a cycle count >= 1");
  if (c.late_effort_cycles < 0 || c.late_effort_cycles > c.deadline_cycles)
    throw std::invalid_argument(
        "late_effort_cycles: expected a cycle count from 0 to effort_deadline_cycles (" +
        std::to_string(c.deadline_cycles) + ")");
  if (c.failover_after_cycles < 1 || c.failover_after_cycles > c.deadline_cycles)
    throw std::invalid_argument(
        "failover_after_cycles: expected a cycle count from 1 to effort_deadline_cycles");
  require(kStandbyWait, c.standby_wait_s);
  return c;
}

}  // namespace

SupervisorCore::SupervisorCore(const robots::ParallelRobot& robot, SupervisorConfig config,
                               SupervisorOutputs& out)
    : robot_(&robot),
      config_(validated(std::move(config))),
      out_(&out),
      n_(robot.num_actuators()),
      checker_(robot, config_.limits, config_.dt),
      states_(config_, n_, robot.num_dof()),
      events_(out, states_),
      records_(out, states_, clock_, counts_),
      resumption_(config_, out, events_),
      watchdog_(config_),
      controllers_(config_, states_, resumption_, events_),
      commands_(config_, n_, checker_, out, states_, resumption_, clock_),
      stops_(robot, config_, {states_, commands_, checker_, events_, resumption_, watchdog_, out}),
      arbiter_(config_, n_, {states_, commands_, resumption_, stops_, checker_, records_, counts_}),
      gate_(config_, controllers_, states_, events_, records_, counts_),
      saturation_(config_, events_, counts_),
      summary_(std::max(1L, std::lround(0.1 / config_.dt))),
      handover_(n_, config_.swap_handover_s),
      q_(n_),
      q_dot_(n_),
      tau_(n_),
      out_tau_(n_),
      X_(robot.num_dof()),
      answered_X_(robot.num_dof()) {}

void SupervisorCore::on_state(const msg::JointState& s, std::int64_t now_ns) noexcept {
  clock_.now_ns = now_ns;
  switch (states_.arrive(s, now_ns, commands_.answered())) {
    case PlantStates::Arrival::kNew:
      break;
    case PlantStates::Arrival::kFuture: {
      ++counts_.future_states;
      if (const auto d = summary_.add(Check::kFutureSeq, seq()); d.raise)
        events_.raise(msg::REASON_OUT_OF_ORDER_SEQ, msg::STOP_NONE, -1,
                      static_cast<double>(s.seq()),
                      static_cast<double>(commands_.answered() + 1 + kMaxLead),
                      "a state claims seq %llu, beyond what the plant can have reached: ignored "
                      "(%lld in all)",
                      static_cast<unsigned long long>(s.seq()), static_cast<long long>(d.total));
      return;
    }
    default:  // another robot's, re-sent or late
      return;
  }
  if (s.seq() >= 1) gate_.start();  // the clocked run: a second writer is foreign from now on
  arbiter_.on_new_state();
}

void SupervisorCore::on_effort(const msg::Effort& effort, std::int64_t now_ns, std::uint64_t writer,
                               std::uint64_t writer_key) noexcept {
  clock_.now_ns = now_ns;
  const int index = controllers_.index(effort.controller_id().c_str());  // −1: not the graph's
  switch (gate_.admit(effort, index, writer, writer_key)) {
    case WriterGate::Admission::kAdmitted:
      break;
    case WriterGate::Admission::kConflictAtStart:
      stops_.latch(kWriterConflict);
      stops_.torque_off("two writers for one controller id");
      return;
    case WriterGate::Admission::kRefused:
      return;
  }
  const bool from_active = index == controllers_.active();  // the graph's ids are unique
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
  const long long newest = states_.have() ? as_seq(states_.newest().seq()) : -1;
  const bool future = claimed > newest + kMaxLead || claimed < 0;
  const bool resent = index >= 0 && !future && controllers_.keep_newest(index, effort);
  if (!from_active) {
    ++counts_.shadows;  // a shadow controller: recorded by the logger, never forwarded
    return;
  }
  // From the resume cycle on, only an answer computed on the re-timed reference drives: one on
  // the reference the resume replaced is no answer (nor for the watchdog). A controller that
  // learnt of the resume late answers the state again.
  const bool on_reference =
      claimed < resumption_.resume_at() || effort.segment() == resumption_.segment();
  if (effort.ready() && !future && on_reference) watchdog_.on_answer(claimed, now_ns);
  if (const Verdict* v = arbiter_.file(effort, claimed, newest, future, on_reference, resent))
    reject_effort(effort, *v);
}

void SupervisorCore::reject_effort(const msg::Effort& e, const Verdict& v) noexcept {
  ++counts_.rejected;
  const auto d = summary_.add(v.check, seq());
  records_.record(e, to_string(v.check), event_reason(v.check), v.actuator, v.value, v.limit,
                  d.total);
  // The drives keep applying the last command sent: the next effort's rate, or the stop's, is
  // judged against that (a trip zeroes the checker's baseline).
  (void)checker_.set_last_output(commands_.applied());
  // A non-finite effort of the active controller: it is lost; a healthy standby takes over
  // (this effort stays rejected, on record) instead of the stop.
  if (v.check == Check::kNonFinite && v.input == Input::kEffort && mode() == Mode::kRunning &&
      std::strcmp(e.controller_id().c_str(), controllers_.active_id().c_str()) == 0)
    if (const int c = controllers_.healthy_standby(); c >= 0) {
      make_active(c, msg::REASON_FAILOVER, "a non-finite effort");
      return;
    }
  const msg::StopCategory stop = config_.reactions.of(v.check);
  if (stop != msg::STOP_NONE) {
    summary_.mark_reported(v.check);  // the trip's event tells
    stops_.trip(v, stop);
    return;
  }
  if (!d.raise) return;
  char text[160];
  format_verdict(text, sizeof text, v);
  if (d.unreported > 1)
    events_.raise(event_reason(v.check), stop, v.actuator, v.value, v.limit,
                  "%s (rejected; %lld since the last event, %lld in all)", text,
                  static_cast<long long>(d.unreported), static_cast<long long>(d.total));
  else
    events_.raise(event_reason(v.check), stop, v.actuator, v.value, v.limit,
                  "%s (rejected; %lld in all)", text, static_cast<long long>(d.total));
}

void SupervisorCore::make_active(int c, msg::EventReason reason, const char* why) noexcept {
  if (reason == msg::REASON_FAILOVER) {
    ++counts_.failovers;
    events_.raise(msg::REASON_FAILOVER, msg::STOP_NONE, -1, std::nan(""), std::nan(""),
                  "controller '%s' lost (%s): failover to '%s'", controllers_.active_id().c_str(),
                  why ? why : "", controllers_.id(c).c_str());
    // Lost: not waited for, until it answers the current state again.
    controllers_.set_out_of_step(controllers_.active());
  }
  out_->active(controllers_.make_active(c, seq(), reason));
  const msg::Effort& newest = controllers_.newest(c);
  arbiter_.hand_to(newest);
  handover_.start(commands_.drives_effort());  // bumpless: from what the drives apply
  // Its watchdog runs from now: silent for effort_deadline_cycles → the configured stop (or the
  // next standby); the old controller's DDS flags are not its own.
  watchdog_.restart(as_seq(newest.seq()), seq(), clock_.now_ns);
  saturation_.reset();
  stops_.set_mode(mode(), reason == msg::REASON_FAILOVER ? "failover" : "swap");
}

void SupervisorCore::controller_lost(const char* why) noexcept {
  if (mode() != Mode::kRunning) return;
  if (const int c = controllers_.healthy_standby(); c >= 0) {
    make_active(c, msg::REASON_FAILOVER, why);
    return;
  }
  const msg::StopCategory stop = config_.reactions.controller_lost;
  events_.raise(msg::REASON_LIVELINESS_LOST, stop, -1, std::nan(""), std::nan(""),
                "controller '%s' lost: %s", controllers_.active_id().c_str(), why);
  if (stop == msg::STOP_NONE) return;
  stops_.latch(kControllerLost);
  stops_.stop(stop, kControllerLost);
}

void SupervisorCore::scheduled_swap() noexcept {
  const int c = controllers_.take_due_swap(seq());
  if (c < 0 || c == controllers_.active()) return;
  if (const char* refusal = controllers_.swap_refusal(c)) {
    events_.raise(msg::REASON_NO_HEALTHY_CONTROLLER, msg::STOP_NONE, -1, std::nan(""), std::nan(""),
                  "swap to '%s' scheduled for this cycle not made: it %s",
                  controllers_.id(c).c_str(), refusal);
    return;
  }
  const std::string_view by = controllers_.scheduled_by();
  events_.raise(msg::REASON_SWAP, msg::STOP_NONE, -1, std::nan(""), std::nan(""),
                "active controller %s -> %s (scheduled by %.*s)", controllers_.active_id().c_str(),
                controllers_.id(c).c_str(), static_cast<int>(by.size()), by.data());
  make_active(c, msg::REASON_SWAP);
}

void SupervisorCore::complete_reset() noexcept {
  // From a hold (power on) the controller takes over bumplessly from the holding effort; from
  // torque off it starts with its own (a hand-over from zero would let the robot sag).
  if (mode() == Mode::kHolding) handover_.start(commands_.applied());
  stops_.clear_for_resume();
  checker_.reset();
  // The rate limit holds across the reset: its baseline is what the drives apply (the holding
  // effort, or zero after torque off: torque comes back as a ramp).
  (void)checker_.set_last_output(commands_.applied());
  saturation_.reset();
  resumption_.complete();
  stops_.set_mode(Mode::kRunning, "reset");
}

bool SupervisorCore::step(const SupervisorLink& link) noexcept {
  clock_.now_ns = link.now_ns;
  const auto arrived = states_.take_flags();
  // The watchdog runs once the active controller has answered (swap: once the new one has).
  watchdog_.flag(link);
  if (mode() == Mode::kRunning && watchdog_.armed() && states_.have()) {
    const auto& f = watchdog_.judge(link, controllers_, seq(), clock_.now_ns);
    if (f.kind == ControllerWatchdog::Finding::Kind::kFailOver)
      make_active(f.standby, msg::REASON_FAILOVER, f.why.data());
    else if (f.kind == ControllerWatchdog::Finding::Kind::kLost)
      controller_lost(f.why.data());
  }
  if (link.shutdown) stops_.shutdown("the supervisor's process got SIGTERM");
  if (!states_.have()) return true;
  if (const double silent_s = states_.silent_s(clock_.now_ns);
      !done() && silent_s > config_.plant_timeout_s) {
    events_.raise(
        msg::REASON_LIVELINESS_LOST, msg::STOP_CAT0, -1, silent_s, config_.plant_timeout_s,
        "plant lost: no state for %.1f s (bound %.1f s) after cycle %lld; the run is over",
        silent_s, config_.plant_timeout_s, seq());
    stops_.latch(kPlantLost);
    states_.mark_lost();
    stops_.torque_off("plant lost");
    return false;
  }
  // The plant's end-of-run notice (seq = samples, also after a fault of its own): no cycle to
  // command, nothing to check.
  if (done()) return false;
  if (arrived.repeated && commands_.answered() == seq()) {
    // Lockstep recovery: the same command again, not recomputed — unless torque went off since
    // it was sent (a stop the plant has not seen yet must not be overtaken by its re-send).
    if (mode() == Mode::kStopped && commands_.last().mode() == msg::MODE_RUN)
      commands_.send(msg::MODE_TORQUE_OFF, out_tau_);
    else
      commands_.resend();
    return true;
  }
  if (arrived.new_state && states_.drive_fault()) {
    // The supervisor learns of it from the state: stopped, latched, until a reset.
    if (!stops_.fault() || stops_.fault_cause() != kDriveFault) {
      events_.raise(msg::REASON_COMMAND_TIMEOUT, msg::STOP_CAT0, -1, std::nan(""), std::nan(""),
                    "the drives removed torque (their watchdog): stopped until a reset");
      stops_.latch(kDriveFault);
      stops_.torque_off("drive fault");
    }
  } else if (arrived.new_state && resumption_.resetting()) {
    resumption_.begin(seq(), stops_.paused_at(), states_.newest());  // the drives left their fault
  }
  // The resume cycle (before this state's checks: the reset starts the checker afresh).
  if (arrived.new_state && resumption_.due(seq())) complete_reset();
  if (arrived.new_state) {
    states_.load(q_, q_dot_, X_);
    const auto& r = checker_.check_state(states_.newest().seq(), q_, q_dot_, X_);
    if (r.tripped) (void)checker_.set_last_output(commands_.applied());  // the drives apply it
    if (r.tripped && !r.rejected && r.first_trip >= 0) {
      const auto& v = r.verdicts[r.first_trip];
      stops_.trip(v, config_.reactions.of(v.check));
    }
    if (states_.newest().flags() & msg::STATE_FLAG_SHUTDOWN)
      stops_.shutdown("the plant's process is ending");
    if (mode() == Mode::kReady && !stops_.ending()) stops_.set_mode(Mode::kRunning, "");
    scheduled_swap();
  }
  if (gate_.holds_start(link.effort_writers, clock_.now_ns)) return true;
  if (commands_.answered() != seq()) command_cycle();
  return true;
}

void SupervisorCore::command_cycle() noexcept {
  if (mode() == Mode::kReady) return;
  if (mode() == Mode::kRunning && forward()) return;
  arbiter_.drop_pending(mode());  // the stop commands, not the controller
  stops_.command();
}

bool SupervisorCore::forward() noexcept {
  if (!arbiter_.has_pending()) return true;  // waiting for the active controller
  if (!config_.realtime && !controllers_.standbys_answered(clock_.now_ns - states_.arrived_ns()))
    return true;  // … and the standbys (lockstep)
  // Rejected, no stop: the plant holds its last — unless a standby took over (a non-finite
  // effort) and answers this state: its effort is this state's command.
  auto rejected = [this](const Verdict& v) {
    saturation_.reset();
    reject_effort(arbiter_.take_pending(), v);
    if (mode() != Mode::kRunning) return false;  // tripped into a stop: it commands this cycle
    if (arbiter_.has_pending()) command_cycle();
    return true;
  };
  if (Verdict v; config_.torque_pd && !drive_fields_ok(arbiter_.pending(), n_, v))
    return rejected(v);
  const msg::Effort& pending = arbiter_.pending();
  for (int i = 0; i < n_; ++i) tau_[i] = pending.tau()[i];
  const long long k = as_seq(pending.seq());  // the state it answers (late: an older one)
  // [bumpless transfer] after a swap, dt since the previous forwarded effort (a missed cycle
  // decays too); without one, the offset is zero and the effort passes unchanged.
  handover_.apply(static_cast<double>(handed_at_ >= 0 ? k - handed_at_ : 1) * config_.dt, tau_);
  handed_at_ = k;
  // Checked at the pose of the state its command answers: a late effort's own, not the newest —
  // the internal force (I − R)Γ moves with R at the pose [4.47], and the drive box is built on
  // the projector it was judged with.
  const auto allowance = static_cast<std::uint64_t>(arbiter_.late_allowance());
  const RecentState* late = states_.answered_by(&pending);
  if (late)
    for (int i = 0; i < answered_X_.size(); ++i) answered_X_[i] = late->x[i];
  const auto& r =
      late ? checker_.check_effort_at(answered_X_, pending.seq(), tau_, out_tau_, allowance)
           : checker_.check_effort(pending.seq(), tau_, out_tau_, allowance);
  if (r.tripped) return rejected(r.trip_verdict());
  const msg::Effort law = arbiter_.take_pending();  // fixed-size: its gains and reference go along
  if (const Verdict* sustained = saturation_.observe(r, k))
    stops_.trip(*sustained, config_.reactions.of(Check::kSustainedSaturation));
  if (mode() != Mode::kRunning) return false;
  counts_.late_forwarded += commands_.send(msg::MODE_RUN, out_tau_, &law, r.count > 0);
  watchdog_.on_forwarded(seq());  // the controller drove
  return true;
}

std::string SupervisorCore::reset_refusal(const SupervisorLink& link) {
  if (std::string refusal = stops_.refusal_under_way(); !refusal.empty()) return refusal;
  if (const auto& k = gate_.conflict(); k.controller >= 0)
    return "two writers under controller id '" + controllers_.id(k.controller) +
           "': one of them must go first";
  if (std::string refusal = stops_.refusal_cause_persists(); !refusal.empty()) return refusal;
  if (link.effort_writers == 0) return "cause persists: no controller publishes efforts";
  if (config_.realtime && states_.have() &&
      seq() - watchdog_.last_answer() > config_.deadline_cycles)
    return "cause persists: no recent effort from '" + controllers_.active_id() + "'";
  return {};
}

SupervisorCore::Reply SupervisorCore::request(msg::RequestVerb verb, std::string_view arg,
                                              std::string_view client, const SupervisorLink& link,
                                              std::uint64_t at_seq) {
  clock_.now_ns = link.now_ns;
  if (stops_.ending() && verb != msg::VERB_STOP)
    return {false, "the cell is ending: it takes no reset or swap"};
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
      events_.raise(msg::REASON_OPERATOR_STOP, stop, -1, std::nan(""), std::nan(""),
                    "operator stop, category %d (%.*s)", c, static_cast<int>(client.size()),
                    client.data());
      if (mode() == Mode::kStopped) {
        resumption_.cancel();  // a reset waiting for the drives is called off
        return {true, "already stopped"};
      }
      stops_.stop(stop, "operator stop");
      return {true, "category " + std::to_string(c) + " stop: " + to_string(mode())};
    }
    case msg::VERB_RESET: {
      if (std::string refusal = reset_refusal(link); !refusal.empty()) return {false, refusal};
      // The drives' latched fault first (CiA 402 fault reset): torque-off commands carry the
      // reset until a state says the fault is gone; then the resume, from that cycle.
      resumption_.accept(client, states_.drive_fault());
      if (resumption_.resetting()) return {true, "resetting the drives' fault, then resuming"};
      resumption_.begin(seq(), stops_.paused_at(), states_.newest());
      return {true, "resuming at cycle " + std::to_string(resumption_.resume_at())};
    }
    case msg::VERB_SWAP: {
      const int c = controllers_.index(arg);
      if (c < 0) return {false, "no controller '" + std::string(arg) + "' in the graph"};
      if (at_seq > 0) return controllers_.schedule_swap(c, static_cast<long long>(at_seq), client);
      if (c == controllers_.active())
        return {true, "active=" + controllers_.active_id() + " already"};
      if (const char* refusal = controllers_.swap_refusal(c)) {
        std::string why = "controller '" + std::string(arg) + "' " + refusal;
        if (std::string_view(refusal).find("reset") != std::string_view::npos)
          why += " (segment " + std::to_string(controllers_.newest(c).segment()) + ", not " +
                 std::to_string(resumption_.segment()) + ")";
        return {false, why};
      }
      events_.raise(msg::REASON_SWAP, msg::STOP_NONE, -1, std::nan(""), std::nan(""),
                    "active controller %s -> %s", controllers_.active_id().c_str(),
                    controllers_.id(c).c_str());
      make_active(c, msg::REASON_SWAP);
      return {true, "active=" + controllers_.active_id()};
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
      events_.raise(event_reason(check), msg::STOP_NONE, -1, std::nan(""), std::nan(""),
                    "%s: %lld rejected since the last event (%lld in all)", to_string(check).data(),
                    static_cast<long long>(left), static_cast<long long>(summary_.total(check)));
      summary_.mark_reported(check);
    }
  }
  watchdog_.close();
  stops_.end_of_run();
}

}  // namespace pkm::supervisor
