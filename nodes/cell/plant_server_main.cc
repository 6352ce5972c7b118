// plant_server: the simulated PKM (true model + sensors + drives) and the loop's clock. In
// lockstep mode it advances only when the command answering state k has arrived (the state is
// re-sent until then: it is best-effort), so a run is deterministic and as fast as the graph.
#include <cstdio>
#include <fstream>
#include <vector>

#include <pkm/msg/pkm_msgs.h>

#include "cell_node.h"
#include "drive_guard.h"
#include "pkm/sim/loop_parts.h"

using namespace pkm;
using namespace std::chrono_literals;

int main(int argc, char** argv) {
  cell::Node node(argc, argv, config::PLANT_SERVER, "plant_server",
                  "[--record CSV] [--state-readers N]");
  auto& log = node.log();
  auto& loop = node.loop();
  const auto& scenario = node.scenario();
  const auto& o = node.options();
  const int samples = node.samples();
  const double dt = node.dt();
  const int hold_cycles = node.graph().hold_cycles();
  // Who reads the state: every controller, the supervisor and the logger (--state-readers: a
  // different number).
  const int state_readers =
      o.state_readers > 0 ? o.state_readers
                          : static_cast<int>(node.graph().nodes_of(config::CONTROLLER).size()) + 2;
  const auto trajectory = scenario.make_trajectory();
  auto plant = scenario.make_plant();
  const int n = plant.robot().num_actuators();
  references::JointReference start;
  robots::Kinematics k_start;
  if (references::joint_reference(plant.robot(), trajectory->sample(0.0), start, k_start) !=
      robots::GeometryStatus::kOk) {
    log.critical("cycle 0: the trajectory's start pose is unreachable");
    return 1;
  }
  sim::PlantSide side(std::move(plant), scenario.sensors_and_drives(), scenario.payload_events(),
                      start.X, dt);
  sim::TrackingMetrics metrics(side.plant().robot());
  auto& participant = node.participant();
  runtime::Writer<msg::JointState> states(participant, "state", runtime::TopicKind::kState);
  runtime::Reader<msg::Command> commands(participant, "command", runtime::TopicKind::kCommand);
  runtime::Reader<msg::Setpoint> setpoints(participant, "setpoint", runtime::TopicKind::kSetpoint);
  loop.watch(states);
  loop.watch(commands);
  runtime::Reader<msg::NodeStatus> statuses(participant, "status", runtime::TopicKind::kStatus);
  loop.watch(setpoints);
  loop.watch(statuses);
  std::ofstream record;
  if (!o.record.empty()) {
    record.open(o.record);
    // One row per cycle: what arrived (fresh or held, its latency, its mode), what was
    // commanded, what the drives applied, and the true pose after the cycle's sample.
    record << "k,fresh,latency_ns,mode";
    for (const char* col : {"commanded", "applied"})
      for (int i = 0; i < n; ++i) record << ',' << col << i;
    for (int i = 0; i < side.plant().robot().num_dof(); ++i) record << ",X" << i;
    record << '\n';
    record.precision(17);
  }
  const std::uint64_t id = node.robot_id();
  cell::SetpointBuffer buffer(samples);
  auto take_setpoints = [&] { buffer.take_all(setpoints); };
  // The supervisor's state, from its status; its liveliness is the command stream's.
  const std::string supervisor = node.graph().nodes_of(config::SUPERVISOR).front().name;
  msg::NodeState supervisor_state = msg::NODE_STARTING;
  auto take_statuses = [&] {
    msg::NodeStatus s;
    while (statuses.take(s))
      if (supervisor == s.node().c_str()) supervisor_state = s.state();
  };
  auto poll = [&](long long cycle) {
    node.set_cycle(static_cast<std::uint64_t>(std::max(cycle, 0ll)), cycle);
    return node.poll();
  };
  // No effort is applied until the supervisor says it is ready, and the run starts once every
  // expected reader of the state (controllers, trajectory, logger …) is matched, so nothing
  // misses cycle 0.
  node.set_state(msg::NODE_READY, "waiting for the supervisor and " +
                                      std::to_string(state_readers) + " state readers");
  while (!loop.stopped() &&
         ((supervisor_state != msg::NODE_READY && supervisor_state != msg::NODE_RUNNING) ||
          commands.core().matched() == 0 || states.core().matched() < state_readers)) {
    loop.wait(50ms);
    take_statuses();
    take_setpoints();
    (void)poll(0);
  }
  const bool realtime = node.realtime();
  log.info("cycle 0: supervisor ready, running {} samples in {}", samples,
           realtime ? "realtime" : "lockstep");
  node.set_state(msg::NODE_RUNNING, realtime ? "realtime" : "lockstep");
  JointVector q, q_dot, tau(n), applied;
  msg::JointState st;
  msg::Command cmd, incoming;
  // Takes every waiting command and keeps the one that answers state k of this robot: a
  // command that fails the filter is never the one applied, whatever arrives after it.
  auto take_command_for = [&](int k) {
    bool found = false;
    while (commands.take(incoming))
      if (incoming.seq() == static_cast<std::uint64_t>(k) && incoming.robot_id() == id &&
          incoming.actuator_count() == n) {
        cmd = incoming;
        found = true;
      }
    return found;
  };
  // The drives' watchdog and latched fault; only the supervisor may command them.
  cell::DriveGuard guard(hold_cycles);
  st.robot_id(id);
  st.actuator_count(static_cast<std::uint16_t>(n));
  st.flags(msg::STATE_FLAG_SIMULATED | msg::STATE_FLAG_TORQUE_ON);
  bool fault = false;
  long long missed_total = 0;
  long long clock_slips = 0;            // cycles started more than a period late
  std::chrono::nanoseconds slipped{0};  // … and by how much, in all
  bool brakes_on = false;
  const int m = side.plant().robot().num_dof();
  st.pose_count(static_cast<std::uint16_t>(m));
  const auto period = std::chrono::nanoseconds(static_cast<long long>(dt * 1e9));
  // The loop's pace: realtime, the control period; lockstep, none or the graph's cap on its rate.
  const double lockstep_max_rate_hz = node.graph().spec().plant().lockstep_max_rate_hz();
  const double pace_s =
      realtime ? dt : (lockstep_max_rate_hz > 0 ? 1.0 / lockstep_max_rate_hz : 0.0);
  auto run_start = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point cycle_start = run_start;
  int k = 0;
  for (; k < samples && !loop.stopped(); ++k) {
    const double t = k * dt;
    if (pace_s > 0 && k > 0) {  // absolute-time periodic loop: cycle k starts at start + k·pace
      cycle_start = run_start + std::chrono::nanoseconds(static_cast<long long>(k * pace_s * 1e9));
      const auto now = std::chrono::steady_clock::now();
      if (realtime && now - cycle_start > period) {
        // More than a period late (the plant itself was not scheduled): the simulated clock
        // slips instead of racing through the cycles it missed, each with no time left for its
        // command — that would turn one stall of the host into a streak of missed commands and
        // a lost controller. Simulated time is unaffected; a drive bridge could not do this.
        ++clock_slips;
        const auto late = std::chrono::duration_cast<std::chrono::nanoseconds>(now - cycle_start);
        slipped += late;
        if (clock_slips <= 20 || clock_slips % 100 == 0)
          log.warn("cycle {}: {:.3f} ms late, the simulated clock slips ({} so far)", k,
                   late.count() * 1e-6, clock_slips);
        run_start += late;
        cycle_start = now;
      }
      std::this_thread::sleep_until(cycle_start);
    }
    if (side.measure(t, q, q_dot) != robots::GeometryStatus::kOk) {
      node.raise(msg::REASON_WORKSPACE_LIMIT, msg::STOP_CAT0,
                 "the simulated platform left its workspace: run stopped",
                 static_cast<std::uint64_t>(k));
      fault = true;
      break;
    }
    st.seq(static_cast<std::uint64_t>(k));
    st.sim_time_s(t);
    for (int i = 0; i < n; ++i) {
      st.q()[i] = q[i];
      st.qdot()[i] = q_dot[i];
    }
    // The simulator knows the pose exactly (a drive bridge would run the forward geometry).
    for (int i = 0; i < m; ++i) st.x()[i] = side.state().X[i];
    bool answered = false;
    std::int64_t latency_ns = -1;
    if (!realtime || k == 0) {
      // Lockstep: re-send the (best-effort) state until its command arrives. Realtime starts
      // the same way — cycle 0 waits for its command, so the clock starts with every node
      // answering, not with a controller still loading its setpoints.
      while (!answered && !loop.stopped()) {
        st.stamp_ns(cell::now_ns());
        states.write(st);
        const auto resend = std::chrono::steady_clock::now() + 20ms;
        while (!answered && std::chrono::steady_clock::now() < resend && !loop.stopped()) {
          loop.wait(2ms);
          if (take_command_for(k)) {
            answered = true;
            latency_ns = cell::now_ns() - st.stamp_ns();  // end to end: state k → command k
          }
          take_setpoints();  // an untaken sample keeps the wait-set triggered: take everything
          take_statuses();
          (void)poll(k);
        }
      }
      if (!answered) break;
      for (int i = 0; i < n; ++i) tau[i] = cmd.mode() == msg::MODE_RUN ? cmd.tau()[i] : 0.0;
      if (k == 0) run_start = std::chrono::steady_clock::now();  // cycle 1 one period on
    } else {
      // Realtime: the command for state k must arrive within this cycle (90 % of the period).
      st.stamp_ns(cell::now_ns());
      states.write(st);
      const auto budget_end =
          cycle_start + std::chrono::nanoseconds(static_cast<long>(0.9 * dt * 1e9));
      while (!answered && !loop.stopped()) {
        if (take_command_for(k)) {
          answered = true;
          latency_ns = cell::now_ns() - st.stamp_ns();
        }
        take_setpoints();
        if (answered || std::chrono::steady_clock::now() >= budget_end) break;
        loop.wait(budget_end - std::chrono::steady_clock::now());
      }
      take_statuses();
      node.set_cycle(static_cast<std::uint64_t>(k), k);
      const auto health = node.poll({}, "command");  // the supervisor's commands
      if (answered)
        for (int i = 0; i < n; ++i) tau[i] = cmd.mode() == msg::MODE_RUN ? cmd.tau()[i] : 0.0;
      const long long missed_before = guard.missed_streak();
      const auto c = guard.realtime_cycle(answered, answered ? cmd.control() : std::uint16_t{0},
                                          health.liveliness_lost > 0);
      if (c.supervisor_lost)
        node.raise(msg::REASON_LIVELINESS_LOST, msg::STOP_CAT0,
                   "supervisor lost (liveliness of its commands): torque off",
                   static_cast<std::uint64_t>(k));
      if (c.commands_back)
        log.warn(
            "cycle {}: commands are back after {} missed cycles: torque stays off until a "
            "fault reset",
            k, missed_before);
      if (c.fault_reset)
        log.info("cycle {}: fault reset by the supervisor: torque with its next command", k);
      if (!answered) {
        ++missed_total;
        node.count_deadline_miss();
      }
      if (c.timed_out)
        node.raise(msg::REASON_COMMAND_TIMEOUT, msg::STOP_CAT0,
                   "no command for " + std::to_string(guard.missed_streak()) +
                       " cycles: torque off (drive-side watchdog)",
                   static_cast<std::uint64_t>(k), -1, static_cast<double>(guard.missed_streak()),
                   static_cast<double>(hold_cycles));
    }
    // Latched: torque stays off for the rest of the run, the other writer gone or not.
    if (const int writers = commands.core().matched(); guard.writers(writers))
      node.raise(msg::REASON_INTERNAL_ERROR, msg::STOP_CAT0,
                 std::to_string(writers) +
                     " command writers matched (only the supervisor may command): torque off",
                 static_cast<std::uint64_t>(k), -1, writers, 1);
    if (!guard.torque_allowed()) tau.setZero();
    while (!buffer.has(k) && !loop.stopped()) {  // the metrics need setpoint k
      take_setpoints();
      if (!buffer.has(k)) loop.wait(2ms);
    }
    bool clipped = false;
    side.actuate(tau, applied, clipped);
    metrics.add(buffer.at(k), side.state(), side.truth(), applied, clipped);
    if (record.is_open()) {
      record << k << ',' << (realtime ? (guard.missed_streak() == 0 ? 1 : 0) : 1) << ','
             << (answered ? latency_ns : -1);
      record << ',' << (answered ? static_cast<int>(cmd.mode()) : -1);
      for (int i = 0; i < n; ++i) record << ',' << tau[i];             // as commanded (or held)
      for (int i = 0; i < n; ++i) record << ',' << applied[i];         // after the drives
      for (int i = 0; i < m; ++i) record << ',' << side.state().X[i];  // the true pose
      record << '\n';
      if (k % 50 == 0) record.flush();  // a killed plant keeps what it recorded
    }
    take_setpoints();
    // Torque off (a command, the drive watchdog or a lost supervisor) engages the brakes.
    const bool brakes = guard.foreign_writer() || guard.drive_fault() ||
                        (answered && cmd.mode() != msg::MODE_RUN) || (!answered && brakes_on);
    brakes_on = brakes;
    st.flags(msg::STATE_FLAG_SIMULATED |
             (brakes ? msg::STATE_FLAG_BRAKES_ON : msg::STATE_FLAG_TORQUE_ON) |
             (realtime && !answered ? msg::STATE_FLAG_COMMAND_HELD : 0u) |
             (guard.drive_fault() ? msg::STATE_FLAG_DRIVE_FAULT : 0u));
    if (brakes) {
      side.hold_brakes();
    } else if (k + 1 < samples && side.integrate(applied) != robots::GeometryStatus::kOk) {
      log.critical("cycle {}: plant integration failed, torque off", k);
      fault = true;
      break;
    }
  }
  // One last state beyond the end tells the other nodes the run is over.
  st.seq(static_cast<std::uint64_t>(samples));
  for (int i = 0; i < 5; ++i) {
    states.write(st);
    std::this_thread::sleep_for(20ms);
  }
  const auto r = metrics.result();
  std::printf(
      "{\"samples\": %d, \"rmse_translation_mm\": %.17g, \"rmse_rotation_deg\": %.17g, "
      "\"rmse_joint\": %.17g, \"missed_commands\": %lld, \"clock_slips\": %lld, "
      "\"slipped_ms\": %.3f, \"fault\": %s}\n",
      r.samples, r.rmse_translation_mm, r.rmse_rotation_deg, r.rmse_joint, missed_total,
      clock_slips, slipped.count() * 1e-6, fault ? "true" : "false");
  node.set_cycle(static_cast<std::uint64_t>(k), k - 1);
  node.set_state(fault ? msg::NODE_FAULT : msg::NODE_STOPPED,
                 std::to_string(missed_total) + " missed commands");
  log.info("cycle {}: done, {} missed commands, the clock slipped {} times ({:.3f} ms)", k,
           missed_total, clock_slips, slipped.count() * 1e-6);
  return fault || k < samples ? 1 : 0;
}
