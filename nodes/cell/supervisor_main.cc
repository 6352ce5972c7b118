// supervisor: the only path from a controller to the drives. Every cycle it checks the measured
// state and the active controller's effort against the graph's limits (supervisor/limits) and
// sends the plant one command per state: the checked effort, a controlled stop's effort
// (supervisor/stop, IEC 60204-1 categories 1 and 2) or torque off (category 0). Its state
// machine: ready → running → stopping → holding (category 2) | stopped (categories 0, 1);
// a trip latches a fault that only a reset request clears, refused while the cause persists.
// Watchdog: the active controller's efforts carry a DDS DEADLINE (effort_deadline_cycles
// periods) and LIVELINESS; no effort for effort_deadline_cycles of the plant's cycles → the
// configured stop.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <optional>
#include <string_view>

#include <pkm/msg/pkm_msgs.h>

#include "pkm/controllers/hand_over.h"
#include "pkm/supervisor/rejection_summary.h"

#include "cell_node.h"
#include "supervisor_config.h"

using namespace pkm;
using namespace std::chrono_literals;

namespace {

enum class Mode { kReady, kRunning, kStopping, kHolding, kStopped };

// How many states an effort may claim beyond the supervisor's newest one (see `future`).
constexpr long long kMaxLead = 3;

const char* mode_name(Mode m) {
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

// The verdict that made `r` a trip (a blank one if none was stored).
supervisor::Verdict first_trip(const supervisor::CheckResult& r) {
  return r.first_trip >= 0 ? r.verdicts[r.first_trip] : supervisor::Verdict{};
}

std::string format_verdict(const supervisor::Verdict& v) {
  char b[160];
  std::snprintf(b, sizeof b, "%s%s%d: value %.6g, limit %.6g",
                std::string(supervisor::to_string(v.check)).c_str(), v.actuator >= 0 ? " at " : "",
                v.actuator, v.value, v.limit);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  cell::Node node(argc, argv, config::SUPERVISOR, "supervisor");
  auto& log = node.log();
  auto& loop = node.loop();
  const auto& graph = node.graph();
  const auto& spec = graph.spec().supervisor();
  const auto robot = robots::make_robot(node.scenario().spec().robot());
  const int n = robot.num_actuators(), samples = node.samples();
  const double dt = node.dt();
  std::string active = graph.active_controller();
  // Every controller's newest effort (shadows answer every state too), so that a swap can
  // forward the new controller's answer to the current state at once. Filled here: the loop
  // only overwrites entries.
  std::map<std::string, msg::Effort, std::less<>> newest_effort;
  for (const auto& c : graph.nodes_of(config::CONTROLLER)) newest_effort[c.controller_id];
  // Bumpless swap (and resume from a category-2 hold), as Controller::hand_over() does in
  // process: the first forwarded effort is the one being applied, the difference to the
  // controller's own then decays as exp(−t/τ).
  controllers::HandOver handover(n, graph.swap_handover_s());
  long long handed_at = -1;  // seq of the last effort forwarded through it
  auto& participant = node.participant();

  std::optional<supervisor::LimitChecker> checker;
  std::optional<supervisor::ControlledStop> stop1, stop2;
  try {
    checker.emplace(robot, cell::make_limits(spec, robot), dt);
    stop1.emplace(robot, dt, cell::make_stop_config(spec.controlled_stop(), 1, dt));
    stop2.emplace(robot, dt, cell::make_stop_config(spec.controlled_stop(), 2, dt));
  } catch (const std::exception& e) {
    log.critical("cycle 0: {}: bad supervisor configuration: {}", graph.path().string(), e.what());
    return 2;
  }
  const cell::Reactions reactions(spec);
  // A category-2 hold drifting further than this from its standstill pose is no hold.
  const double hold_drift_max_m = spec.controlled_stop().hold_drift_max_m() > 0
                                      ? spec.controlled_stop().hold_drift_max_m()
                                      : 0.002;

  // The watchdog: a DEADLINE of effort_deadline_cycles periods requested on the efforts (the
  // controllers offer 2 periods: compatible). Lockstep has no clock: the table's 1 s stall rule.
  const int deadline_cycles = graph.effort_deadline_cycles();
  // Deep enough that efforts arriving together (a stalled pass, a re-send) are each judged, and
  // each rejection recorded: a keep-last-1 reader would drop the older unseen.
  runtime::Reader<msg::Effort> efforts(participant, "effort", runtime::TopicKind::kEffort, 64,
                                       node.realtime() ? deadline_cycles * dt : 0.0);
  runtime::Reader<msg::JointState> states(participant, "state", runtime::TopicKind::kState);
  runtime::Writer<msg::Command> commands(participant, "command", runtime::TopicKind::kCommand);
  // Every effort of the active controller not forwarded, one sample each (the logger records
  // them); events only summarise them (RejectionSummary).
  runtime::Writer<msg::Rejection> rejections_out(participant, "rejections",
                                                 runtime::TopicKind::kRejection);
  loop.watch(efforts, runtime::NodeLoop::Wake::kInline);  // the command leaves from the DDS thread
  loop.watch(states, runtime::NodeLoop::Wake::kInline);
  loop.watch(commands);

  Mode mode = Mode::kReady;
  bool fault = false;
  std::string fault_cause;  // check name of the latched fault
  std::string reset_by;     // a reset waiting for the drives' fault reset (who asked), or empty
  supervisor::ControlledStop* stopping = nullptr;
  msg::JointState state, incoming;
  bool have_state = false;
  long long answered = -1;  // seq of the last state a command was sent for
  long long repeats = 0;    // re-sent answers to a state already answered (lockstep, cycle 0)
  std::int64_t last_active_effort_ns = 0;
  long long last_active_effort_seq = -1;  // the newest seq the active controller answered
  bool seen_active_effort = false;
  bool dds_flagged = false;  // DEADLINE missed or LIVELINESS lost since its last effort
  long long rejected = 0, saturated = 0, shadows = 0, not_ready = 0, unforwarded = 0;
  long long superseded = 0, state_not_seen = 0;
  std::array<long long, 5> while_stopped{};  // per Mode: efforts not applied in that mode
  msg::Effort effort;
  msg::Rejection rejection;
  // At most one event per check and 0.1 s of run time (in cycles: sums of dt drift).
  supervisor::RejectionSummary summary(std::max(1L, std::lround(0.1 / dt)));
  std::optional<msg::Effort> pending;  // the active controller's effort for the current state
  std::optional<msg::Effort> early;    // … or for a state not yet received
  std::array<long long, 16> trips{};   // per check, tripping verdicts
  msg::Command command;
  command.robot_id(node.robot_id());
  command.actuator_count(static_cast<std::uint16_t>(n));
  JointVector q(n), q_dot(n), tau(n), out(n), scratch(n), applied = JointVector::Zero(n);
  PoseVector X(robot.num_dof());
  robots::Kinematics k_measured;

  auto publish_mode = [&](const std::string& why) {
    const msg::NodeState s = mode == Mode::kReady      ? msg::NODE_READY
                             : mode == Mode::kRunning  ? msg::NODE_RUNNING
                             : mode == Mode::kStopping ? msg::NODE_STOPPING
                             : mode == Mode::kHolding  ? msg::NODE_HOLDING
                             : fault                   ? msg::NODE_FAULT
                                                       : msg::NODE_STOPPED;
    node.set_state(s, "active=" + active + (fault ? " fault=" + fault_cause : "") +
                          (why.empty() ? "" : " (" + why + ")"));
  };
  auto send = [&](msg::CommandMode m, const JointVector& t) {
    command.seq(state.seq());
    command.state_stamp_ns(state.stamp_ns());
    command.mode(m);
    for (int i = 0; i < n; ++i) command.tau()[i] = m == msg::MODE_RUN ? t[i] : 0.0;
    command.supervisor_stamp_ns(cell::now_ns());
    command.control(!reset_by.empty() && m == msg::MODE_TORQUE_OFF
                        ? msg::COMMAND_CONTROL_FAULT_RESET
                        : std::uint16_t{0});
    commands.write(command);
    answered = static_cast<long long>(state.seq());
    applied = m == msg::MODE_RUN ? t : JointVector::Zero(n);
    (void)checker->set_last_output(applied);
  };
  auto load_state = [&] {
    for (int i = 0; i < n; ++i) {
      q[i] = state.q()[i];
      q_dot[i] = state.qdot()[i];
    }
    for (int i = 0; i < X.size(); ++i) X[i] = state.x()[i];
  };
  // Enters a stop of category `stop` (operator request or trip).
  auto enter_stop = [&](msg::StopCategory stop, const std::string& why) {
    if (stop == msg::STOP_CAT0 || !have_state) {
      mode = Mode::kStopped;
      stopping = nullptr;
    } else {
      supervisor::ControlledStop* s = stop == msg::STOP_CAT2 ? &*stop2 : &*stop1;
      load_state();
      PoseVector X_dot = PoseVector::Zero(X.size());
      if (robot.try_kinematics_from_joints(q, q_dot, X, k_measured) == robots::GeometryStatus::kOk)
        X_dot = k_measured.X_dot;
      const auto status = s->start(state.seq() * dt, q, q_dot, X, X_dot, applied);
      if (status != supervisor::StopStatus::kOk &&
          status != supervisor::StopStatus::kReferenceFault) {
        node.raise(msg::REASON_INTERNAL_ERROR, msg::STOP_CAT0,
                   "controlled stop could not start: torque off", state.seq());
        mode = Mode::kStopped;
        stopping = nullptr;
      } else {
        if (stopping && stopping != s) stopping->reset();
        stopping = s;
        mode = Mode::kStopping;
        log.info("cycle {}: category {} stop: predicted {:.3f} s, {:.1f} mm", state.seq(),
                 s->category(), s->predicted_stopping_time_s(),
                 1e3 * s->predicted_stopping_distance_m());
      }
    }
    publish_mode(why);
  };
  // A tripped check: its event, and the stop its reaction says.
  auto trip = [&](const supervisor::Verdict& v, msg::StopCategory stop) {
    if (stop == msg::STOP_NONE) return;  // rejections: reject_effort()
    // A hold is watched as closely as the motion: any trip during it is torque off.
    if (mode == Mode::kHolding) stop = msg::STOP_CAT0;
    // Once stopping or stopped, a check that persists (the platform still outside its box) is
    // not a new event every cycle: the first of each check is raised, the rest counted.
    const bool stopped_already = mode != Mode::kRunning && mode != Mode::kReady;
    const long long count = ++trips[static_cast<int>(v.check)];
    if (stopped_already && count > 1 && stop != msg::STOP_CAT0) return;
    node.raise(cell::event_reason(v.check), stop, format_verdict(v), state.seq(), v.actuator,
               v.value, v.limit);
    if (mode == Mode::kStopped) return;
    if (!fault) {
      fault = true;
      fault_cause = std::string(supervisor::to_string(v.check));
    }
    // A stop already under way continues, unless this trip asks for a harder one.
    if (mode == Mode::kStopping || mode == Mode::kHolding) {
      if (stop != msg::STOP_CAT0) return;
    }
    enter_stop(stop, fault_cause);
  };
  // One sample on `rejections` for an effort of the active controller that is not forwarded
  // (allocation-free: fixed-size strings), so that the recording holds every one.
  auto record_rejection = [&](const msg::Effort& e, std::string_view check, msg::EventReason reason,
                              int actuator, double value, double limit, std::int64_t count) {
    rejection.seq(e.seq());
    rejection.state_seq(have_state ? state.seq() : 0);
    rejection.stamp_ns(cell::now_ns());
    rejection.effort_stamp_ns(e.stamp_ns());
    rejection.value(value);
    rejection.limit(limit);
    rejection.count(static_cast<std::uint64_t>(count));
    rejection.reason(reason);
    rejection.actuator(static_cast<std::int16_t>(actuator));
    rejection.controller_id(e.controller_id());
    rejection.check(check.data());  // the checks' names are NUL-terminated literals
    rejections_out.write(rejection);
  };
  // An effort that was not judged bad but is not applied: the supervisor is stopping or stopped,
  // a second answer replaced it, or the state it answers never reached the supervisor. On
  // record, no event (the events tell the stop; the others are transport artefacts).
  auto not_forwarded = [&](const msg::Effort& e, std::string_view why, long long& count) {
    ++unforwarded;
    record_rejection(e, why, msg::REASON_NONE, -1, static_cast<double>(e.seq()), std::nan(""),
                     ++count);
  };
  // A checked effort that is not forwarded: recorded; an event for the first of its check and
  // then at most one per 100 ms of run time (with the count), or the stop its reaction says.
  auto reject_effort = [&](const msg::Effort& e, const supervisor::Verdict& v) {
    ++rejected;
    const auto d = summary.add(v.check, have_state ? static_cast<std::int64_t>(state.seq()) : 0);
    record_rejection(e, supervisor::to_string(v.check), cell::event_reason(v.check), v.actuator,
                     v.value, v.limit, d.total);
    const msg::StopCategory stop = reactions.of(v.check);
    // A trip zeroes the checker's rate baseline (its `out`); rejected with no stop, the drives
    // keep applying the last command sent, and the next effort's rate is judged against that.
    if (stop == msg::STOP_NONE) (void)checker->set_last_output(applied);
    if (stop != msg::STOP_NONE) {
      summary.mark_reported(v.check);  // the trip's event tells
      trip(v, stop);
    } else if (d.raise) {
      node.raise(cell::event_reason(v.check), stop,
                 format_verdict(v) + " (rejected; " +
                     (d.unreported > 1 ? std::to_string(d.unreported) + " since the last event, "
                                       : std::string()) +
                     std::to_string(d.total) + " in all)",
                 state.seq(), v.actuator, v.value, v.limit);
    }
  };
  auto controller_lost = [&](const std::string& why) {
    if (mode != Mode::kRunning) return;
    node.raise(msg::REASON_LIVELINESS_LOST, reactions.controller_lost(),
               "controller '" + active + "' lost: " + why, state.seq());
    if (reactions.controller_lost() == msg::STOP_NONE) return;
    fault = true;
    fault_cause = std::string(cell::kControllerLost);
    enter_stop(reactions.controller_lost(), fault_cause);
  };
  // The drives removed torque by themselves (their watchdog) and latched it.
  auto drive_fault = [&] { return have_state && (state.flags() & msg::STATE_FLAG_DRIVE_FAULT); };
  auto complete_reset = [&](std::string client) {  // a copy: reset_by is cleared here
    // From a hold (power on) the controller takes over bumplessly from the holding effort;
    // from torque off it starts with its own (a hand-over from zero would let the robot sag).
    if (mode == Mode::kHolding) handover.start(applied);
    if (stopping) stopping->reset();
    stopping = nullptr;
    checker->reset();
    trips.fill(0);
    fault = false;
    fault_cause.clear();
    reset_by.clear();
    mode = Mode::kRunning;
    node.raise(msg::REASON_NONE, msg::STOP_NONE, "reset by " + client + ": running", state.seq());
    publish_mode("reset");
  };
  // Why a reset must be refused now (empty: it may go ahead).
  auto reset_refusal = [&]() -> std::string {
    if (mode == Mode::kRunning || mode == Mode::kReady) return "nothing to reset";
    if (mode == Mode::kStopping) return "a stop is under way";
    if (have_state) {
      load_state();
      supervisor::LimitChecker probe(robot, checker->limits(), dt);
      const auto& r = probe.check_state(state.seq(), q, q_dot, X);
      if (r.tripped) return "cause persists: " + format_verdict(r.verdicts[r.first_trip]);
    }
    if (efforts.core().matched() == 0) return "cause persists: no controller publishes efforts";
    if (node.realtime() && have_state &&
        static_cast<long long>(state.seq()) - last_active_effort_seq > deadline_cycles)
      return "cause persists: no recent effort from '" + active + "'";
    return {};
  };
  auto on_request = [&](const msg::Request& r) {
    const std::string arg = r.argument().c_str();
    switch (r.verb()) {
      case msg::VERB_STOP: {
        // Exactly "0", "1" or "2" (empty: 1); anything else stops nothing.
        const int c = arg.empty()                                         ? 1
                      : arg.size() == 1 && arg[0] >= '0' && arg[0] <= '2' ? arg[0] - '0'
                                                                          : -1;
        if (c < 0) {
          node.reply(r, false, "stop category must be 0, 1 or 2, not '" + arg + "'");
          return;
        }
        const msg::StopCategory stop = c == 0   ? msg::STOP_CAT0
                                       : c == 1 ? msg::STOP_CAT1
                                                : msg::STOP_CAT2;
        node.raise(msg::REASON_OPERATOR_STOP, stop,
                   "operator stop, category " + std::to_string(c) + " (" + r.client().c_str() + ")",
                   state.seq());
        if (mode == Mode::kStopped) {
          node.reply(r, true, "already stopped");
          return;
        }
        enter_stop(stop, "operator stop");
        node.reply(r, true,
                   std::string("category ") + std::to_string(c) + " stop: " + mode_name(mode));
        return;
      }
      case msg::VERB_RESET: {
        const std::string refusal = reset_refusal();
        if (!refusal.empty()) {
          node.reply(r, false, refusal);
          return;
        }
        if (drive_fault()) {
          // The drives' latched fault first (CiA 402 fault reset): torque-off commands carry the
          // reset until a state says the fault is gone; then the reset below, at that cycle.
          reset_by = r.client().c_str();
          node.reply(r, true, "resetting the drives' fault, then running");
          return;
        }
        complete_reset(r.client().c_str());
        node.reply(r, true, "running");
        return;
      }
      case msg::VERB_SWAP: {
        bool known = false;
        for (const auto& c : graph.nodes_of(config::CONTROLLER)) known |= c.controller_id == arg;
        if (!known) {
          node.reply(r, false, "no controller '" + arg + "' in the graph");
          return;
        }
        if (arg == active) {
          node.reply(r, true, "active=" + active + " already");
          return;
        }
        const msg::Effort& newest = newest_effort[arg];
        // Only to a controller that answers: it must be running as a shadow, on these states.
        if (!newest.ready() ||
            (have_state &&
             newest.seq() + static_cast<std::uint64_t>(deadline_cycles) < state.seq())) {
          node.reply(r, false, "controller '" + arg + "' sends no recent efforts (is it running?)");
          return;
        }
        node.raise(msg::REASON_SWAP, msg::STOP_NONE, "active controller " + active + " -> " + arg,
                   state.seq());
        active = arg;
        pending.reset();
        // The new controller's answer to the current state, if it is here already.
        if (have_state && newest.seq() == state.seq() &&
            answered != static_cast<long long>(state.seq()))
          pending = newest;
        handover.start(applied);  // the last command sent
        // Its watchdog runs from now: silent for effort_deadline_cycles → the configured stop.
        last_active_effort_seq = static_cast<long long>(newest.seq());
        last_active_effort_ns = cell::now_ns();
        seen_active_effort = true;
        publish_mode("swap");
        node.reply(r, true, "active=" + active);
        return;
      }
      default:
        node.reply(r, false, "the supervisor takes stop, reset, swap and status");
    }
  };

  // Ready once the plant reads our commands and the active controller publishes.
  log.info("cycle 0: active controller '{}', effort deadline {} cycles", active, deadline_cycles);
  while (!loop.stopped() && (commands.core().matched() == 0 || efforts.core().matched() == 0)) {
    loop.wait(20ms);
    while (states.take(incoming)) {
    }
    while (efforts.take(effort)) {
    }
    (void)node.poll(on_request);
  }
  publish_mode("");

  // The cycle: run by this thread after a wake-up (requests, the 5 ms timeout) and, where the
  // backend can (Cyclone), by the DDS thread that delivered a state or an effort — the command
  // leaves without waking this thread (NodeLoop::run).
  loop.run(5ms, [&] {
    if (have_state && static_cast<long long>(state.seq()) >= samples) return false;
    bool new_state = false, repeated_state = false;
    while (states.take(incoming)) {
      if (incoming.robot_id() != node.robot_id()) continue;  // another cell's plant
      if (!have_state || incoming.seq() > state.seq()) {
        state = incoming;
        have_state = true;
        new_state = true;
        if (pending)
          not_forwarded(*pending, "superseded", superseded);  // its state was never commanded
        pending.reset();
        if (early && early->seq() == state.seq()) pending = early;
        if (early && early->seq() < state.seq())
          not_forwarded(*early, "state_not_seen", state_not_seen);
        if (early && early->seq() <= state.seq()) early.reset();
      } else if (incoming.seq() == state.seq()) {
        repeated_state = true;  // lockstep: the plant re-sent it, our command may be lost
      }
    }
    while (efforts.take(effort)) {
      // An effort for another robot, or of another size, is for no state of ours: never kept
      // for a swap, and from the active controller a trip (default category 0).
      const bool foreign = effort.robot_id() != node.robot_id() || effort.actuator_count() != n;
      if (foreign) {
        if (active == effort.controller_id().c_str())
          reject_effort(effort, {supervisor::Check::kWrongRobot, -1,
                                 static_cast<double>(effort.actuator_count()),
                                 static_cast<double>(n), true, supervisor::Input::kEffort});
        continue;
      }
      // A re-sent answer: the controller answers a state the plant re-sent (lockstep recovery,
      // the start handshake) with the effort it already sent for it.
      const auto claimed = static_cast<long long>(effort.seq());
      // From the future: further ahead than the plant can be (the supervisor takes its states
      // before its efforts, so a genuine answer leads by a state or two). Rejected, recorded,
      // and it never moves the watchdog nor makes a silent shadow look fresh for a swap.
      const long long newest = have_state ? static_cast<long long>(state.seq()) : -1;
      const bool future = claimed > newest + kMaxLead || claimed < 0;
      bool resent = false;
      if (const auto it = newest_effort.find(std::string_view(effort.controller_id().c_str()));
          it != newest_effort.end() && !future) {
        resent = it->second.ready() && effort.ready() && effort.seq() == it->second.seq();
        if (!it->second.ready() || effort.seq() >= it->second.seq()) it->second = effort;
      }
      if (active != effort.controller_id().c_str()) {
        ++shadows;  // a shadow controller: recorded by the logger, never forwarded
        continue;
      }
      if (effort.ready() && !future) {
        // The watchdog counts answers: a controller that only says "not ready" (its kinematics
        // failed, …) is as lost as a silent one.
        last_active_effort_ns = cell::now_ns();
        last_active_effort_seq = std::max(last_active_effort_seq, claimed);
        dds_flagged = false;
        // Cycle 0 is the plant's start handshake (it waits for command 0, then starts its
        // clock): the watchdog runs from the first effort of the clocked run.
        if (effort.seq() >= 1) seen_active_effort = true;
      }
      if (future) {
        reject_effort(effort,
                      {supervisor::Check::kFutureSeq, -1, static_cast<double>(claimed),
                       static_cast<double>(newest + kMaxLead), true, supervisor::Input::kSeq});
      } else if (!effort.ready()) {  // warming up (no setpoint yet): never forwarded, on record
        record_rejection(effort, "not_ready", msg::REASON_NONE, -1, static_cast<double>(claimed),
                         std::nan(""), ++not_ready);
      } else if (claimed <= answered && resent) {
        // Nothing wrong: that state has its command. On record, as every effort not applied,
        // but no event (a lockstep run re-sends now and then).
        record_rejection(effort, "repeated_seq", msg::REASON_STALE_SEQ, -1,
                         static_cast<double>(claimed), static_cast<double>(answered + 1),
                         ++repeats);
      } else if (have_state && effort.seq() == state.seq() && claimed != answered) {
        if (pending)
          not_forwarded(*pending, "superseded", superseded);  // a second answer replaces it
        pending = effort;
      } else if (!have_state || effort.seq() > state.seq()) {
        if (early) not_forwarded(*early, "superseded", superseded);
        early = effort;  // the controller was faster than our copy of the state
      } else if (claimed <= answered && mode != Mode::kRunning) {
        // Stopping, holding or stopped: the stop answered that state without the controller
        // (in lockstep the plant is then a state on before the controller's answer arrives).
        not_forwarded(effort, mode_name(mode), while_stopped[static_cast<int>(mode)]);
      } else if (claimed == answered) {
        // A second, different answer to the state just answered: too late to apply.
        reject_effort(effort, {supervisor::Check::kStaleSeq, -1, static_cast<double>(claimed),
                               static_cast<double>(answered + 1), true, supervisor::Input::kSeq});
      } else {
        // Late or out of order: the checker classifies it (recorded, never applied).
        for (int i = 0; i < n; ++i) tau[i] = effort.tau()[i];
        const auto& r = checker->check_effort(effort.seq(), tau, scratch);
        if (r.tripped) reject_effort(effort, first_trip(r));
      }
    }
    node.set_cycle(have_state ? state.seq() : 0, have_state ? state.seq() : -1);
    const auto health = node.poll(on_request, "effort");
    // The watchdog runs once the active controller has answered (swap: once the new one has).
    // DDS raises it (DEADLINE of effort_deadline_cycles periods, LIVELINESS); realtime decides
    // in the plant's cycles: the controller has not answered the last effort_deadline_cycles
    // states. A stall of the whole host (the plant's clock included) is no controller loss, and
    // a lease lapses on a starved host too. Lockstep has no clock: a lost liveliness confirmed by
    // as long a silence.
    dds_flagged = dds_flagged || health.deadline_missed > 0 || health.liveliness_lost > 0;
    if (mode == Mode::kRunning && seen_active_effort && have_state) {
      if (node.realtime()) {
        const long long silent = static_cast<long long>(state.seq()) - last_active_effort_seq;
        if (silent >= deadline_cycles)
          controller_lost(std::string(health.liveliness_lost > 0 ? "liveliness lost, "
                                      : dds_flagged              ? "deadline missed, "
                                                                 : "") +
                          "no effort for " + std::to_string(silent) + " cycles (deadline " +
                          std::to_string(deadline_cycles) + ")");
      } else if (dds_flagged &&
                 cell::now_ns() - last_active_effort_ns >= deadline_cycles * dt * 1e9) {
        controller_lost("liveliness lost, no effort for " + std::to_string(deadline_cycles * dt) +
                        " s");
      }
    }
    if (!have_state) return true;
    // The plant's end-of-run notice (seq = samples, also after a fault of its own): no cycle to
    // command, nothing to check.
    if (static_cast<long long>(state.seq()) >= samples) return false;
    if (repeated_state && answered == static_cast<long long>(state.seq())) {
      commands.write(command);  // lockstep recovery: the same command again, not recomputed
      return true;
    }
    if (new_state && drive_fault()) {
      // The supervisor learns of it from the state: stopped, latched, until a reset.
      if (!fault || fault_cause != "drive_fault") {
        node.raise(msg::REASON_COMMAND_TIMEOUT, msg::STOP_CAT0,
                   "the drives removed torque (their watchdog): stopped until a reset",
                   state.seq());
        fault = true;
        fault_cause = "drive_fault";
        if (mode != Mode::kStopped) enter_stop(msg::STOP_CAT0, fault_cause);
        publish_mode("drive fault");
      }
    } else if (new_state && !reset_by.empty()) {
      complete_reset(reset_by);  // the drives left their fault: this cycle runs
    }
    if (new_state) {
      load_state();
      const auto& r = checker->check_state(state.seq(), q, q_dot, X);
      if (r.tripped && !r.rejected && r.first_trip >= 0) {
        const auto& v = r.verdicts[r.first_trip];
        trip(v, reactions.of(v.check));
      }
      if (mode == Mode::kReady) {
        mode = Mode::kRunning;
        publish_mode("");
      }
    }
    if (answered == static_cast<long long>(state.seq())) return true;
    switch (mode) {
      case Mode::kReady:
        break;
      case Mode::kRunning: {
        if (!pending) break;  // waiting for the active controller
        for (int i = 0; i < n; ++i) tau[i] = pending->tau()[i];
        const long long k = static_cast<long long>(state.seq());
        // [bumpless transfer] after a swap, dt since the previous forwarded effort (a missed
        // cycle decays too); without one, the offset is zero and the effort passes unchanged.
        handover.apply(static_cast<double>(handed_at >= 0 ? k - handed_at : 1) * dt, tau);
        handed_at = k;
        const auto& r = checker->check_effort(pending->seq(), tau, out);
        if (r.tripped) {
          reject_effort(*pending, first_trip(r));
          pending.reset();
          if (mode == Mode::kRunning) break;  // rejected, no stop: the plant holds its last
        } else {
          pending.reset();
          if (r.count > 0 && saturated++ % 1000 == 0)  // saturation: recorded, not a trip
            node.raise(cell::event_reason(r.verdicts[0].check), msg::STOP_NONE,
                       format_verdict(r.verdicts[0]) + " (saturated)", state.seq(),
                       r.verdicts[0].actuator, r.verdicts[0].value, r.verdicts[0].limit);
          send(msg::MODE_RUN, out);
          break;
        }
        [[fallthrough]];  // tripped into a stop: this cycle's command comes from the stop
      }
      case Mode::kStopping:
      case Mode::kHolding: {
        if (pending)
          not_forwarded(*pending, mode_name(mode),
                        while_stopped[static_cast<int>(mode)]);  // the stop commands, not it
        pending.reset();
        if (mode == Mode::kStopped) {
          send(msg::MODE_TORQUE_OFF, out);
          break;
        }
        load_state();
        const auto status = stopping->step(state.seq() * dt, q, q_dot, out);
        if (status != supervisor::StopStatus::kOk || stopping->overdue(state.seq() * dt)) {
          node.raise(msg::REASON_INTERNAL_ERROR, msg::STOP_CAT0,
                     "controlled stop failed: torque off", state.seq());
          mode = Mode::kStopped;
          stopping = nullptr;
          publish_mode("controlled stop failed");
          send(msg::MODE_TORQUE_OFF, out);
          break;
        }
        // A stop's or hold's effort passes the same checks as a controller's (effort and rate
        // limits, internal force, finite; saturated where the graph says so). One it cannot make
        // within them is no safe stop: torque off (category 0).
        for (int i = 0; i < n; ++i) tau[i] = out[i];
        if (const auto& r = checker->check_effort(state.seq(), tau, out); r.tripped) {
          const supervisor::Verdict v = first_trip(r);
          node.raise(cell::event_reason(v.check), msg::STOP_CAT0,
                     "the " + std::string(mode_name(mode)) + " effort fails " + format_verdict(v) +
                         ": torque off",
                     state.seq(), v.actuator, v.value, v.limit);
          mode = Mode::kStopped;
          stopping = nullptr;
          publish_mode("stop effort out of limits");
          send(msg::MODE_TORQUE_OFF, out);
          break;
        }
        if (mode == Mode::kHolding && stopping->hold_drift_m() > hold_drift_max_m) {
          node.raise(msg::REASON_WORKSPACE_LIMIT, msg::STOP_CAT0,
                     "the hold drifted " + std::to_string(1e3 * stopping->hold_drift_m()) +
                         " mm from its standstill pose (bound " +
                         std::to_string(1e3 * hold_drift_max_m) + " mm): torque off",
                     state.seq(), -1, stopping->hold_drift_m(), hold_drift_max_m);
          mode = Mode::kStopped;
          stopping = nullptr;
          publish_mode("hold drifted");
          send(msg::MODE_TORQUE_OFF, out);
          break;
        }
        send(msg::MODE_RUN, out);
        if (mode == Mode::kStopping && stopping->phase() == supervisor::StopPhase::kHolding) {
          mode = Mode::kHolding;
          node.raise(msg::REASON_NONE, msg::STOP_CAT2,
                     "standstill after " + std::to_string(stopping->actual_stopping_time_s()) +
                         " s, " + std::to_string(1e3 * stopping->actual_stopping_distance_m()) +
                         " mm: holding",
                     state.seq());
          publish_mode("holding");
        } else if (stopping->phase() == supervisor::StopPhase::kDone) {
          node.raise(msg::REASON_NONE, msg::STOP_CAT1,
                     "standstill after " + std::to_string(stopping->actual_stopping_time_s()) +
                         " s, " + std::to_string(1e3 * stopping->actual_stopping_distance_m()) +
                         " mm: torque off",
                     state.seq());
          mode = Mode::kStopped;
          stopping = nullptr;
          publish_mode("standstill");
        }
        break;
      }
      case Mode::kStopped:
        if (pending)
          not_forwarded(*pending, mode_name(mode), while_stopped[static_cast<int>(mode)]);
        pending.reset();
        send(msg::MODE_TORQUE_OFF, out);
        break;
    }
    return true;
  });
  // Rejections since each check's last event: one closing event each, so that the events
  // account for every rejection (the `rejections` topic holds each one).
  for (int i = 0; i < supervisor::RejectionSummary::kChecks; ++i) {
    const auto check = supervisor::RejectionSummary::check_at(i);
    if (const auto left = summary.unreported(check); left > 0) {
      node.raise(cell::event_reason(check), msg::STOP_NONE,
                 std::string(supervisor::to_string(check)) + ": " + std::to_string(left) +
                     " rejected since the last event (" + std::to_string(summary.total(check)) +
                     " in all)",
                 state.seq());
      summary.mark_reported(check);
    }
  }
  std::this_thread::sleep_for(200ms);  // let the last reliable command be acknowledged
  if (mode == Mode::kRunning) mode = Mode::kStopped;
  publish_mode("end of run");
  log.info(
      "cycle {}: done ({}), rejected {}, saturated {}, shadow efforts {}, re-sent {}, not ready "
      "{}, "
      "not forwarded {}",
      state.seq(), mode_name(mode), rejected, saturated, shadows, repeats, not_ready, unforwarded);
  return 0;
}
