// supervisor: the process around SupervisorCore (supervisor/core), the only path from a
// controller to the drives. It moves messages: the plant's states and the controllers' efforts
// in, the operator's requests in and their replies out, the core's commands to the plant, its
// rejection records to the logger, its events and mode to everyone. Every decision is the
// core's; see supervisor_core.h for the modes, the checks and the watchdog.
#include <pkm/msg/pkm_msgs.h>

#include "conflict_namer.h"
#include "pkm/supervisor/supervisor_core.h"
#include "supervisor_component.h"
#include "supervisor_config.h"

using namespace pkm;
using namespace std::chrono_literals;

namespace {

// The core's outputs, onto DDS and the node's log and status.
class NodeOutputs final : public supervisor::SupervisorOutputs {
 public:
  NodeOutputs(cell::Node& node, runtime::Writer<msg::Command>& commands,
              runtime::Writer<msg::Rejection>& rejections, runtime::Writer<msg::Resume>& resumes,
              runtime::Writer<msg::ActiveController>& actives)
      : node_(node),
        commands_(commands),
        rejections_(rejections),
        resumes_(resumes),
        actives_(actives) {}
  void attach(const supervisor::SupervisorCore& core) { core_ = &core; }

  void command(const msg::Command& c) override { commands_.write(c); }
  void rejection(const msg::Rejection& r) override { rejections_.write(r); }
  void event(const supervisor::SupervisorEvent& e) override {
    node_.raise(e.reason, e.stop, e.text.data(), e.seq, e.actuator, e.value, e.limit);
  }
  // RT (the supervisor's cycle may run on a DDS receive thread): formatted in place.
  void mode_changed(std::string_view why) override {
    if (!core_) return;
    const auto& stops = core_->stops();
    const std::string_view cause = stops.fault() ? stops.fault_cause() : std::string_view();
    char detail[256];
    std::snprintf(
        detail, sizeof detail, "active=%s%s%.*s%s%.*s%s", core_->controllers().active_id().c_str(),
        cause.empty() ? "" : " fault=", static_cast<int>(cause.size()), cause.data(),
        why.empty() ? "" : " (", static_cast<int>(why.size()), why.data(), why.empty() ? "" : ")");
    node_.set_state(stops.node_state(), detail);
  }
  void note(std::string_view text) override { node_.log().info("{}", text); }
  void resume(const msg::Resume& r) override { resumes_.write(r); }
  void active(const msg::ActiveController& a) override { actives_.write(a); }

 private:
  cell::Node& node_;
  runtime::Writer<msg::Command>& commands_;
  runtime::Writer<msg::Rejection>& rejections_;
  runtime::Writer<msg::Resume>& resumes_;
  runtime::Writer<msg::ActiveController>& actives_;
  const supervisor::SupervisorCore* core_ = nullptr;
};

// What the supervisor reads and writes.
struct SupervisorTopics {
  // Deep enough that efforts arriving together (a stalled pass, a re-send) are each judged, and
  // each rejection recorded. The DEADLINE of effort_deadline_cycles periods (realtime) and the
  // LIVELINESS are the watchdog's DDS half.
  runtime::Reader<msg::Effort> efforts;
  runtime::Reader<msg::JointState> states;
  runtime::Writer<msg::Command> commands;
  runtime::Writer<msg::Rejection> rejections;
  runtime::Writer<msg::Resume> resumes;
  runtime::Writer<msg::ActiveController> actives;

  SupervisorTopics(cell::Node& node, int deadline_cycles)
      : efforts(node.participant(), "effort", runtime::TopicKind::kEffort, 64,
                node.realtime() ? deadline_cycles * node.dt() : 0.0),
        states(node.participant(), "state", runtime::TopicKind::kState),
        commands(node.participant(), "command", runtime::TopicKind::kCommand),
        rejections(node.participant(), "rejections", runtime::TopicKind::kRejection),
        resumes(node.participant(), "resume", runtime::TopicKind::kResume),
        actives(node.participant(), "active", runtime::TopicKind::kActive) {
    // The command leaves from the DDS thread that delivered the state or effort (NodeLoop::run).
    node.loop().watch(efforts, runtime::NodeLoop::Wake::kInline);
    node.loop().watch(states, runtime::NodeLoop::Wake::kInline);
    node.loop().watch(commands);
  }
};

// "episodes=E longest=L at=S ge2=… ge3=…": one population of the active controller's silences
// while a standby answered (bench/failover_stalls.sh reads these lines).
std::string describe(const supervisor::SilenceHistogram::Population& p) {
  std::string s = "episodes=" + std::to_string(p.episodes) +
                  " longest=" + std::to_string(p.longest) + " at=" + std::to_string(p.longest_at);
  for (std::size_t i = 0; i < p.at_least.size(); ++i)
    s += " ge" + std::to_string(supervisor::SilenceHistogram::kBounds[i]) + "=" +
         std::to_string(p.at_least[i]);
  return s;
}

// The run's end in the log: what became of the efforts, and (realtime, with standbys) how far
// the active controller fell behind them.
void log_summary(cell::Node& node, const supervisor::SupervisorCore& core) {
  auto& log = node.log();
  const auto& c = core.counts();
  log.info(
      "cycle {}: done ({}), rejected {}, saturated {}, shadow efforts {}, re-sent {}, not ready "
      "{}, not forwarded {}, forwarded late {}, future states {}, foreign {}",
      core.seq(), supervisor::to_string(core.mode()), c.rejected, c.saturated, c.shadows, c.repeats,
      c.not_ready, c.unforwarded, c.late_forwarded, c.future_states, c.foreign);
  if (node.realtime() && node.graph().nodes_of(config::CONTROLLER).size() > 1) {
    const auto& s = core.watchdog().silences();
    log.info("cycle {}: active controller's silences while a standby answered, first {} cycles: {}",
             core.seq(), s.startup_cycles(), describe(s.startup()));
    log.info("cycle {}: active controller's silences while a standby answered, after: {}",
             core.seq(), describe(s.steady()));
  }
}

// The core from the graph, into `core`; false (said in the log) when the configuration is
// invalid.
bool make_core(std::optional<supervisor::SupervisorCore>& core, cell::Node& node,
               const robots::ParallelRobot& robot, NodeOutputs& outputs) {
  try {
    core.emplace(robot,
                 supervisor::make_supervisor_config(node.graph(), robot, node.robot_id(),
                                                    node.samples(), node.dt()),
                 outputs);
    return true;
  } catch (const std::exception& e) {
    node.log().critical("cycle 0: {}: bad supervisor configuration: {}",
                        node.graph().path().string(), e.what());
    return false;
  }
}

// Until the plant reads our commands and the active controller publishes: what arrives before
// is dropped, requests are answered.
template <class OnRequest>
void wait_for_the_loop(cell::Node& node, runtime::Writer<msg::Command>& commands,
                       runtime::Reader<msg::Effort>& efforts,
                       runtime::Reader<msg::JointState>& states, const OnRequest& on_request) {
  msg::JointState state;
  msg::Effort effort;
  while (!node.loop().stopped() &&
         (commands.core().matched() == 0 || efforts.core().matched() == 0)) {
    node.loop().wait(20ms);
    while (states.take(state)) {
    }
    while (efforts.take(effort)) {
    }
    (void)node.poll(on_request);
  }
}

// The start gate's conflict (two writers under one controller id): the participants named, in
// the log and as an event, once discovery found them (never blocking the cycle).
void name_conflict(cell::Node& node, const supervisor::SupervisorCore& core,
                   supervisor::ConflictNamer& namer) {
  const auto& conflict = core.writer_conflict();
  if (conflict.controller < 0) return;
  namer.ask(core.controllers().id(conflict.controller), conflict.first, conflict.second);
  const std::string& id = core.controllers().id(conflict.controller);
  if (std::array<std::string, 2> who; namer.take_answer(who)) {
    node.log().critical(
        "cycle {}: controller id '{}' is written by {} and by {}: the cell does not start; stop "
        "the process that should not write under it, then reset",
        core.seq(), id, who[0], who[1]);
    for (const auto& w : who)  // an event each: the event text is short (idl: string<128>)
      node.raise(msg::REASON_FOREIGN_WRITER, msg::STOP_NONE, "'" + id + "' written by " + w,
                 static_cast<std::uint64_t>(std::max(core.seq(), 0LL)));
  }
}

}  // namespace

static int run_supervisor(cell::Node& node) {
  auto& log = node.log();
  auto& loop = node.loop();
  const auto& graph = node.graph();
  const auto robot = node.scenario().robot();
  const int deadline_cycles = graph.effort_deadline_cycles();
  SupervisorTopics topics(node, deadline_cycles);
  auto& [efforts, states, commands, rejections, resumes, actives] = topics;

  NodeOutputs outputs(node, commands, rejections, resumes, actives);
  std::optional<supervisor::SupervisorCore> core;
  if (!make_core(core, node, robot, outputs)) return 2;
  outputs.attach(*core);
  outputs.active(
      core->controllers().record());  // transient-local: who drives, for every controller
  auto link = [&](const cell::Node::Health& h) {
    return supervisor::SupervisorLink{cell::now_ns(), efforts.core().matched(), h.deadline_missed,
                                      h.liveliness_lost, loop.shutdown_requested()};
  };
  auto on_request = [&](const msg::Request& r) {
    const auto reply =
        core->request(r.verb(), r.argument().c_str(), r.client().c_str(), link({}), r.at_seq());
    node.reply(r, reply.ok, reply.message);
  };

  // Ready once the plant reads our commands and the active controller publishes.
  log.info("cycle 0: active controller '{}', effort deadline {} cycles",
           core->controllers().active_id(), deadline_cycles);
  wait_for_the_loop(node, commands, efforts, states, on_request);
  outputs.mode_changed("");
  // From here on SIGTERM/SIGINT bring the robot to rest first (a category 1 stop, on record);
  // the node ends with the plant's end of run (runtime::NodeLoop::kShutdownGrace at most).
  loop.set_on_shutdown(runtime::NodeLoop::OnShutdown::kBringToRest);

  // The cycle: run by this thread after a wake-up (requests, the 5 ms timeout) and, where the
  // backend can (Cyclone), by the DDS thread that delivered a state or an effort — the command
  // leaves without waking this thread (NodeLoop::run).
  msg::JointState state;
  msg::Effort effort;
  std::uint64_t writer = 0;  // [issue 26] each controller id answers from its own writer
  supervisor::ConflictNamer namer(node.participant().config(), efforts.core());
  loop.run(5ms, [&] {
    if (core->done()) return false;
    while (efforts.core().take_gone_writer(writer)) core->on_writer_gone(writer);
    while (states.take(state)) core->on_state(state, cell::now_ns());
    while (efforts.take(effort, writer))
      core->on_effort(effort, cell::now_ns(), writer, efforts.core().participant_key(writer));
    name_conflict(node, *core, namer);
    node.set_cycle(static_cast<std::uint64_t>(core->seq()), core->have_state() ? core->seq() : -1);
    const auto health = node.poll(on_request, "effort");
    return core->step(link(health));
  });
  core->finish();
  namer.wait_for_answer(3s);  // a conflict's participants, named before the node ends
  name_conflict(node, *core, namer);
  std::this_thread::sleep_for(200ms);  // let the last reliable command be acknowledged
  log_summary(node, *core);
  return 0;
}

const pkm::cell::Component pkm::supervisor::kSupervisor{pkm::config::SUPERVISOR, "",
                                                        run_supervisor};
