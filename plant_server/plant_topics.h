#pragma once
// The plant process's DDS side: its topics, and what it takes from them — the command that
// answers a cycle (no other is ever kept), the setpoints and resumes it scores against, and the
// nodes' status its start gate waits on. Only plant_server's main uses it.
#include <optional>
#include <string>
#include <vector>

#include <pkm/msg/pkm_msgs.h>

#include "cell_node.h"
#include "plant_messages.h"
#include "setpoint_stream.h"

namespace pkm::plant_server {

struct PlantTopics {
  explicit PlantTopics(cell::Node& node)
      : states(node.participant(), "state", runtime::TopicKind::kState),
        commands(node.participant(), "command", runtime::TopicKind::kCommand),
        setpoints(node.participant(), "setpoint", runtime::TopicKind::kSetpoint),
        statuses(node.participant(), "status", runtime::TopicKind::kStatus),
        resumes(node.participant(), "resume", runtime::TopicKind::kResume),
        result(node.participant(), "result", runtime::TopicKind::kResult),
        buffer(node.samples(), node.robot_id()),
        gate(node.graph().nodes_of(config::SUPERVISOR).front().name,
             names_of(node, config::CONTROLLER), names_of(node, config::LOGGER)),
        robot_id_(node.robot_id()) {
    auto& loop = node.loop();
    loop.watch(states), loop.watch(commands), loop.watch(statuses), loop.watch(resumes);
    // Setpoints never wake the loop (taken every cycle): a refill of the streamed window would
    // cost the loop's CPU a wake-up per sample, a burst of missed commands (measured: 10 %).
    loop.watch(setpoints, runtime::Wake::kOnTimeout);
  }

  /// No effort is applied until the supervisor is ready; the run starts once every controller
  /// and the plant hold their setpoints and every expected reader of the state is matched (none
  /// misses cycle 0). Meanwhile the node's state says whom it waits for (pkmctl status).
  void wait_for_start(cell::Node& node, int state_readers) {
    using namespace std::chrono_literals;
    node.set_state(msg::NODE_READY, "waiting for the supervisor, the controllers and " +
                                        std::to_string(state_readers) + " state readers");
    std::string waiting;
    auto& loop = node.loop();
    while (!loop.stopped() &&
           (!gate.open() || !buffer.holds_window(runtime::kSetpointWindow) ||
            commands.core().matched() == 0 || states.core().matched() < state_readers)) {
      loop.wait(50ms);
      take_all();
      if (const auto who = gate.waiting_for(); who != waiting)
        waiting = who,
        node.set_state(msg::NODE_READY, "waiting for " + (who.empty() ? "setpoints" : who));
      node.set_cycle(0, 0);
      (void)node.poll();
    }
  }
  /// Everything waiting but the commands (an untaken sample keeps the wait-set triggered).
  void take_all() {
    buffer.take_all(setpoints);
    for (msg::NodeStatus s; statuses.take(s);) gate.on_status(s);
    buffer.take_resumes(resumes, resume_);  // scored against the re-timed reference
  }
  /// Takes every waiting command and keeps, in `cmd`, the one that answers state k of this
  /// robot (n actuators): a command that fails the filter is never the one applied, whatever
  /// arrives after it. True when one did.
  bool take_answer(long long k, int n, msg::Command& cmd) {
    bool answered = false;
    for (msg::Command c; commands.take(c);)
      if (answers(c, k, robot_id_, n))
        cmd = c, answered = true;
      else if (answers(c, static_cast<long long>(c.seq()), robot_id_, n) &&
               static_cast<long long>(c.seq()) < k && (!late_ || c.seq() > late_->seq()))
        late_ = c;  // an answer to an earlier state, come late
    take_all();
    return answered;
  }
  /// Realtime, no answer to state k in time: the newest late command, if it answers a state
  /// after the last one applied (`applied_seq`): the law's newest effort, which the drives run
  /// at its age (torque + PD), rather than holding an older one — and none older than
  /// `oldest_seq` (what the drives would still hold). Taken once.
  bool take_late(long long applied_seq, long long oldest_seq, msg::Command& cmd) {
    const bool newer = late_ && static_cast<long long>(late_->seq()) > applied_seq &&
                       static_cast<long long>(late_->seq()) >= oldest_seq;
    if (newer) cmd = *late_;
    late_.reset();
    return newer;
  }

  runtime::Writer<msg::JointState> states;
  runtime::Reader<msg::Command> commands;
  runtime::Reader<msg::SetpointBatch> setpoints;
  runtime::Reader<msg::NodeStatus> statuses;
  runtime::Reader<msg::Resume> resumes;
  runtime::Writer<msg::RunResult> result;
  cell::SetpointBuffer buffer;
  StartGate gate;

 private:
  static std::vector<std::string> names_of(const cell::Node& node, config::NodeKind kind) {
    std::vector<std::string> names;
    for (const auto& c : node.graph().nodes_of(kind)) names.push_back(c.name);
    return names;
  }
  std::uint64_t robot_id_;
  std::optional<msg::Command> late_;
  msg::Resume resume_;
};

}  // namespace pkm::plant_server
