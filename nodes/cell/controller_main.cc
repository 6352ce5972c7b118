// controller: hosts one law of the scenario; answers every state sample with an effort keyed by
// its id, using the setpoint of the same index (buffered; waiting for it is an underrun). A
// reset re-times the reference (the supervisor's resume): from its cycle on the setpoints are
// the re-timed ones, and the law restarts on the measured state where its reference changes.
// The one the supervisor announces active (topic `active`) reports running; every other one is
// a standby and computes every state all the same, so that it can take over (swap, failover).
#include <signal.h>

#include <chrono>
#include <cmath>
#include <vector>

#include <pkm/msg/pkm_msgs.h>

#include "cell_node.h"
#include "controller_cycle.h"
#include "fault_injector.h"
#include "pkm/sim/loop_parts.h"

using namespace pkm;
using namespace std::chrono_literals;

int main(int argc, char** argv) {
  cell::Node node(argc, argv, config::CONTROLLER, "controller");
  auto& log = node.log();
  auto& loop = node.loop();
  const auto& scenario = node.scenario();
  const int samples = node.samples();
  const double dt = node.dt();
  const std::string id = node.spec().controller_id;
  cell::ControllerCycle cycle(scenario.make_law(node.spec().controller), dt,
                              scenario.sensors_and_drives());
  auto& side = cycle.side();
  const int n = side.law().num_actuators();
  auto& participant = node.participant();
  runtime::Reader<msg::Setpoint> setpoints(participant, "setpoint", runtime::TopicKind::kSetpoint);
  runtime::Reader<msg::JointState> states(participant, "state", runtime::TopicKind::kState);
  runtime::Writer<msg::Effort> efforts(participant, "effort", runtime::TopicKind::kEffort);
  runtime::Reader<msg::Resume> resumes(participant, "resume", runtime::TopicKind::kResume);
  runtime::Reader<msg::ActiveController> actives(participant, "active",
                                                 runtime::TopicKind::kActive);
  loop.watch(resumes);
  loop.watch(actives);
  loop.watch(setpoints, runtime::Wake::kOnTimeout);      // taken every cycle: no wake-up per sample
  loop.watch(states, runtime::NodeLoop::Wake::kInline);  // the effort leaves from the DDS thread
  loop.watch(efforts);
  // Fault injection (graph: node.inject), to prove the supervisor.
  cell::FaultInjector fault(node.spec().inject, side.law().model());
  cell::SetpointBuffer buffer(samples, node.robot_id());
  long long last_seq = -1, underruns = 0, injected = 0, geometry_failures = 0;
  const std::uint64_t robot = node.robot_id();
  bool wrong_robot_reported = false, wrong_robot_setpoints_reported = false;
  bool pending = false;
  msg::Resume resume;
  msg::JointState state, incoming;
  msg::Effort effort;
  effort.controller_id(id);
  effort.robot_id(node.robot_id());
  log.info("cycle 0: law {} as '{}'", side.law().law(), id);
  if (const auto d = side.law().diagnostics(); !d.empty()) {
    std::string names;  // what Effort.estimates holds, in order
    for (std::size_t i = 0; i < d.size() && i < msg::MAX_ESTIMATES; ++i)
      names += (i ? ", " : "") + d[i].name;
    log.info("cycle 0: Effort.estimates: {}{}", names,
             d.size() > msg::MAX_ESTIMATES ? " (the first " + std::to_string(msg::MAX_ESTIMATES) +
                                                 " of " + std::to_string(d.size()) + ")"
                                           : "");
  }
  // Active or standby: the graph's choice until the supervisor announces one.
  bool active = node.graph().active_controller() == id;
  msg::ActiveController announced;
  // Starting until it holds the trajectory's first window of setpoints, then ready: the plant
  // starts the clock only when every controller is (a backlog still arriving when the clock
  // starts competes with the loop for its CPU: 90 % of the first 200 commands missed, measured).
  // Running from its first answer.
  auto report_progress = [&] {  // the node's state is the one record of where it is
    const auto running = active ? msg::NODE_RUNNING : msg::NODE_STANDBY;
    if (node.state() == msg::NODE_STARTING && buffer.holds_window(runtime::kSetpointWindow))
      node.set_state(msg::NODE_READY,
                     std::string(side.law().law()) + " as " + id + ", holding its setpoints");
    else if ((node.state() == msg::NODE_READY && last_seq >= 0) ||
             ((node.state() == msg::NODE_RUNNING || node.state() == msg::NODE_STANDBY) &&
              node.state() != running))
      node.set_state(running, std::string(side.law().law()) + " as " + id +
                                  (active ? ", active" : ", standby"));
  };
  bool plant_done = false;  // the plant's end-of-run state (seq = samples), also after a fault
  // … or the plant gone: no state (a lockstep plant re-sends its state every 20 ms while it
  // waits) for kPlantGone after one came — a controller frozen past the run's end, a plant that
  // died. Not its writer unmatched: a partition that heals unmatches it for a while.
  constexpr auto kPlantGone = std::chrono::seconds(5);
  auto last_state = std::chrono::steady_clock::now();
  bool plant_seen = false, plant_gone = false;
  // The cycle: run by this thread after a wake-up (setpoints, requests, the 5 ms timeout) and,
  // where the backend can (Cyclone), by the DDS thread that delivered a state — the effort leaves
  // without waking this thread (NodeLoop::run).
  loop.run(5ms, [&] {
    if (buffer.take_all(setpoints) > 0 && !wrong_robot_setpoints_reported) {
      wrong_robot_setpoints_reported = true;  // a trajectory of another robot: never a reference
      log.error(
          "cycle {}: refusing setpoints from another robot; this controller is for {} (id {:x})",
          last_seq + 1, scenario.spec().robot(), robot);
    }
    if (buffer.take_resumes(resumes, resume) > 0) {
      log.info("cycle {}: the reference is re-timed from cycle {} on (segment {})", last_seq + 1,
               resume.resume_seq(), resume.segment());
      // Already answered a state from the resume cycle on, on the old reference (lockstep runs
      // fast): answer it again on the new one.
      if (last_seq >= static_cast<long long>(resume.resume_seq())) pending = true;
    }
    while (actives.take(announced)) {
      if (announced.robot_id() != robot) continue;
      const bool now_active = id == announced.controller_id().c_str();
      if (now_active != active)
        log.info("cycle {}: {} from cycle {} ({})", last_seq + 1, now_active ? "active" : "standby",
                 announced.seq(),
                 announced.reason() == msg::REASON_FAILOVER ? "failover"
                 : announced.reason() == msg::REASON_SWAP   ? "swap"
                                                            : "start");
      active = now_active;
    }
    bool repeated = false;
    while (states.take(incoming)) {
      plant_seen = true;
      last_state = std::chrono::steady_clock::now();
      if (incoming.robot_id() != robot || incoming.actuator_count() != n) {
        // A plant of another robot on our topics: never answer it (a wrong-robot effort could
        // drive the wrong machine), and say so once.
        if (!wrong_robot_reported)
          log.error(
              "cycle {}: refusing state from another robot (id {:x}, {} actuators); this "
              "controller is for {} (id {:x}, {} actuators)",
              incoming.seq(), incoming.robot_id(), incoming.actuator_count(),
              scenario.spec().robot(), robot, n);
        wrong_robot_reported = true;
        continue;
      }
      if (incoming.seq() >= static_cast<std::uint64_t>(samples)) {
        plant_done = true;
        continue;
      }
      if (static_cast<long long>(incoming.seq()) > last_seq) {  // a new sample: compute once
        state = incoming;
        pending = true;
      } else if (static_cast<long long>(incoming.seq()) == last_seq) {
        repeated = true;  // the plant re-sent the state: our effort may have been lost
      }
    }
    if (repeated && !pending) efforts.write(effort);  // answer again, without recomputing
    if (pending && state.seq() < static_cast<std::uint64_t>(samples)) {
      const auto k = static_cast<long long>(state.seq());
      if (fault.crashes_at(k)) {  // a crash at a known cycle, as kill -9 would
        log.critical("cycle {}: fault injected (CRASH): killing this process", k);
        log.flush();
        ::raise(SIGKILL);
      }
      if (!buffer.has(k)) {
        if (underruns++ % 1000 == 0)  // the setpoint is late: an event, not a crash
          log.warn("cycle {}: setpoint {} not here yet (underrun)", k, k);
      } else {
        const std::uint32_t segment = buffer.segment(k);
        const long long ahead = k + cycle.horizon_cycles();  // as far as the trajectory goes
        const bool has_ahead = cycle.horizon_cycles() > 0 && ahead < samples && buffer.has(ahead) &&
                               buffer.segment(ahead) == segment;
        const auto start = cell::now_ns();
        bool restarted = false;
        const bool ok = cycle.answer(state, buffer.at(k), has_ahead ? &buffer.at(ahead) : nullptr,
                                     segment, fault.corrupts_state(k), effort, restarted);
        effort.compute_ns(cell::now_ns() - start);
        effort.stamp_ns(cell::now_ns());
        if (restarted)
          log.info("cycle {}: the law restarts on the measured state (reference segment {})", k,
                   segment);
        if (!ok && geometry_failures++ % 1000 == 0)
          log.error(
              "cycle {}: forward geometry of the measured joints failed: not ready ({} so far)", k,
              geometry_failures);
        msg::Effort sent = effort;  // what a re-send repeats: the true effort
        if (fault.alter(k, side.measured(), sent)) {
          if (injected++ < 10 || injected % 100 == 0)
            log.warn("cycle {}: fault injected ({}, {} so far)", k,
                     config::FaultInjection::Kind_Name(fault.kind()), injected);
          efforts.write(sent);
        } else {
          efforts.write(effort);
        }
        last_seq = k;
        pending = false;
      }
    }
    report_progress();
    node.set_cycle(static_cast<std::uint64_t>(last_seq + 1), last_seq);
    (void)node.poll();
    if (plant_seen && !plant_gone && std::chrono::steady_clock::now() - last_state > kPlantGone) {
      plant_gone = true;
      log.warn("cycle {}: no state from the plant for {} s: ending without its end-of-run notice",
               last_seq + 1, kPlantGone.count());
    }
    return last_seq < samples - 1 && !plant_done && !plant_gone;
  });
  std::this_thread::sleep_for(200ms);  // let the last reliable effort be acknowledged
  node.set_state(msg::NODE_STOPPED, "setpoint underruns " + std::to_string(underruns));
  log.info("cycle {}: done, setpoint underruns {}, faults injected {}", last_seq, underruns,
           injected);
  return 0;
}
