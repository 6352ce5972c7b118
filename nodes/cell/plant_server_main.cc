// plant_server: the simulated PKM (true model + sensors + drives) and the loop's clock. In
// lockstep mode it advances only when the command answering state k has arrived (the state is
// re-sent until then: it is best-effort), so a run is deterministic and as fast as the graph.
#include <cstdio>
#include <fstream>
#include <vector>

#include <pkm/msg/pkm_msgs.h>

#include "cell_node.h"
#include "pkm/sim/loop_parts.h"

using namespace pkm;
using namespace std::chrono_literals;

int main(int argc, char** argv) {
  runtime::NodeLoop loop;
  loop.handle_shutdown_signals();
  const auto o = cell::parse_options(argc, argv, "plant_server",
                                     "[--mode lockstep] [--record CSV] [--state-readers N]");
  auto log = cell::make_logger(o.node);
  const auto scenario = scenarios::Scenario::load(o.scenario);
  const int samples = cell::sample_count(scenario);
  const double dt = 1.0 / scenario.rate_hz();
  const auto trajectory = scenario.make_trajectory();
  auto plant = scenario.make_plant();
  const int n = plant.robot().num_actuators();
  references::JointReference start;
  robots::Kinematics k_start;
  if (references::joint_reference(plant.robot(), trajectory->sample(0.0), start, k_start) !=
      robots::GeometryStatus::kOk) {
    log->critical("cycle 0: the trajectory's start pose is unreachable");
    return 1;
  }
  sim::PlantSide side(std::move(plant), scenario.sensors_and_drives(), scenario.payload_events(),
                      start.X, dt);
  sim::TrackingMetrics metrics(side.plant().robot());
  runtime::Participant participant(
      {o.node, "", "pkm_loopback", o.domain, o.prefix, cell::qos_period(o, dt)});
  runtime::Writer<msg::JointState> states(participant, "state", runtime::TopicKind::kState);
  runtime::Reader<msg::Command> commands(participant, "command", runtime::TopicKind::kCommand);
  runtime::Reader<msg::Setpoint> setpoints(participant, "setpoint", runtime::TopicKind::kSetpoint);
  loop.watch(states);
  loop.watch(commands);
  loop.watch(setpoints);
  std::ofstream record;
  if (!o.record.empty()) {
    record.open(o.record);
    record.precision(17);
  }
  const std::uint64_t id = cell::robot_id(scenario.spec().robot(), o.prefix);
  cell::SetpointBuffer buffer(samples);
  auto take_setpoints = [&] { buffer.take_all(setpoints); };
  auto log_events = [&](long long cycle) {
    for (const auto& e : loop.drain_events())
      log->info("cycle {}: {} on {} ({})", cycle, runtime::to_string(e.kind), e.topic, e.detail);
  };
  // No effort is applied until the supervisor is there (its command reader matched ours), and
  // the run starts once every expected reader of the state (controller, trajectory, logger …)
  // is matched, so nothing misses cycle 0.
  while (!loop.stopped() &&
         (commands.core().matched() == 0 || states.core().matched() < o.state_readers)) {
    loop.wait(50ms);
    log_events(0);
  }
  log->info("cycle 0: supervisor present, running {} samples in lockstep", samples);
  JointVector q, q_dot, tau(n), applied;
  msg::JointState st;
  msg::Command cmd;
  st.robot_id(id);
  st.actuator_count(static_cast<std::uint16_t>(n));
  st.flags(msg::STATE_FLAG_SIMULATED | msg::STATE_FLAG_TORQUE_ON);
  bool fault = false;
  const bool realtime = o.mode == "realtime";
  long long missed_total = 0, missed_streak = 0;
  const auto run_start = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point cycle_start = run_start;
  int k = 0;
  for (; k < samples && !loop.stopped(); ++k) {
    const double t = k * dt;
    if (realtime) {  // absolute-time periodic loop: cycle k starts at start + k·dt
      cycle_start = run_start + std::chrono::nanoseconds(static_cast<long long>(k * dt * 1e9));
      std::this_thread::sleep_until(cycle_start);
    }
    if (side.measure(t, q, q_dot) != robots::GeometryStatus::kOk) {
      log->critical("cycle {}: plant state left the workspace, torque off", k);
      fault = true;
      break;
    }
    st.seq(static_cast<std::uint64_t>(k));
    st.sim_time_s(t);
    for (int i = 0; i < n; ++i) {
      st.q()[i] = q[i];
      st.qdot()[i] = q_dot[i];
    }
    bool answered = false;
    std::int64_t latency_ns = -1;
    if (!realtime) {
      // Lockstep: re-send the (best-effort) state until its command arrives.
      while (!answered && !loop.stopped()) {
        st.stamp_ns(cell::now_ns());
        states.write(st);
        const auto resend = std::chrono::steady_clock::now() + 20ms;
        while (!answered && std::chrono::steady_clock::now() < resend && !loop.stopped()) {
          loop.wait(2ms);
          while (commands.take(cmd))
            if (cmd.seq() == static_cast<std::uint64_t>(k) && cmd.robot_id() == id) {
              answered = true;
              latency_ns = cell::now_ns() - st.stamp_ns();  // end to end: state k → command k
            }
          take_setpoints();  // an untaken sample keeps the wait-set triggered: take everything
          log_events(k);
        }
      }
      if (!answered) break;
      for (int i = 0; i < n; ++i) tau[i] = cmd.mode() == msg::MODE_RUN ? cmd.tau()[i] : 0.0;
    } else {
      // Realtime: the command for state k must arrive within this cycle (90 % of the period).
      st.stamp_ns(cell::now_ns());
      states.write(st);
      const auto budget_end =
          cycle_start + std::chrono::nanoseconds(static_cast<long>(0.9 * dt * 1e9));
      while (!answered && !loop.stopped()) {
        while (commands.take(cmd))
          if (cmd.seq() == static_cast<std::uint64_t>(k) && cmd.robot_id() == id) {
            answered = true;
            latency_ns = cell::now_ns() - st.stamp_ns();
          }
        take_setpoints();
        if (answered || std::chrono::steady_clock::now() >= budget_end) break;
        loop.wait(budget_end - std::chrono::steady_clock::now());
      }
      if (answered) {
        for (int i = 0; i < n; ++i) tau[i] = cmd.mode() == msg::MODE_RUN ? cmd.tau()[i] : 0.0;
        if (missed_streak > o.hold_cycles)
          log->warn("cycle {}: commands are back after {} missed cycles: torque on", k,
                    missed_streak);
        missed_streak = 0;
      } else {
        ++missed_total;
        ++missed_streak;  // hold the last command for a bounded number of cycles, then torque off
        if (missed_streak == o.hold_cycles + 1) {
          log->error("cycle {}: no command for {} cycles: torque off (drive-side watchdog)", k,
                     missed_streak);
        }
        if (missed_streak > o.hold_cycles) tau.setZero();
      }
      log_events(k);
    }
    while (!buffer.has(k) && !loop.stopped()) {  // the metrics need setpoint k
      take_setpoints();
      if (!buffer.has(k)) loop.wait(2ms);
    }
    bool clipped = false;
    side.actuate(tau, applied, clipped);
    metrics.add(buffer.at(k), side.state(), side.truth(), applied, clipped);
    if (record.is_open()) {
      record << k << ',' << (realtime ? (missed_streak == 0 ? 1 : 0) : 1) << ','
             << (answered ? latency_ns : -1);
      for (int i = 0; i < n; ++i) record << ',' << applied[i];
      record << '\n';
    }
    take_setpoints();
    if (k + 1 < samples && side.integrate(applied) != robots::GeometryStatus::kOk) {
      log->critical("cycle {}: plant integration failed, torque off", k);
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
      "\"rmse_joint\": %.17g, \"missed_commands\": %lld, \"fault\": %s}\n",
      r.samples, r.rmse_translation_mm, r.rmse_rotation_deg, r.rmse_joint, missed_total,
      fault ? "true" : "false");
  log->info("cycle {}: done, {} missed commands", k, missed_total);
  return fault || k < samples ? 1 : 0;
}
