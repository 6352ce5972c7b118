// trajectory: streams the scenario's setpoints (index, time, Cartesian sample, joint references)
// ahead of the plant, at most a window ahead of the last state seen.
#include <pkm/msg/pkm_msgs.h>

#include "cell_node.h"

using namespace pkm;
using namespace std::chrono_literals;

int main(int argc, char** argv) {
  runtime::NodeLoop loop;
  loop.handle_shutdown_signals();
  const auto o = cell::parse_options(argc, argv, "trajectory", "");
  auto log = cell::make_logger(o.node);
  const auto scenario = scenarios::Scenario::load(o.scenario);
  const auto trajectory = scenario.make_trajectory();
  const auto model = robots::make_robot(scenario.spec().robot());
  const int n = model.num_actuators(), samples = cell::sample_count(scenario);
  const double dt = 1.0 / scenario.rate_hz();
  runtime::Participant participant(
      {o.node, "", "pkm_loopback", o.domain, o.prefix, cell::qos_period(o, dt)});
  runtime::Writer<msg::Setpoint> setpoints(participant, "setpoint", runtime::TopicKind::kSetpoint);
  runtime::Reader<msg::JointState> states(participant, "state", runtime::TopicKind::kState);
  loop.watch(states);
  const std::uint64_t id = cell::robot_id(scenario.spec().robot(), o.prefix);
  long long last_state = -1;
  int published = 0;
  references::JointReference ref;
  robots::Kinematics k;
  msg::Setpoint sp;
  msg::JointState st;
  log->info("cycle 0: streaming {} samples of {} at {} Hz", samples, trajectory->name(),
            scenario.rate_hz());
  while (!loop.stopped()) {
    while (published < samples && published <= last_state + runtime::kSetpointWindow) {
      const auto s = trajectory->sample(published * dt);
      sp.index(static_cast<std::uint64_t>(published));
      sp.time_s(s.time_s);
      sp.robot_id(id);
      sp.pose_count(4);
      sp.actuator_count(static_cast<std::uint16_t>(n));
      sp.flags(published == samples - 1 ? msg::SETPOINT_FLAG_LAST : 0);
      for (int a = 0; a < 4; ++a) {
        sp.xd()[a] = s.position[a];
        sp.xd_dot()[a] = s.velocity[a];
        sp.xd_ddot()[a] = s.acceleration[a];
      }
      if (references::joint_reference(model, s, ref, k) == robots::GeometryStatus::kOk)
        for (int i = 0; i < n; ++i) {
          sp.qd()[i] = ref.q[i];
          sp.qd_dot()[i] = ref.q_dot[i];
          sp.qd_ddot()[i] = ref.q_ddot[i];
        }
      if (!setpoints.write(sp)) log->warn("cycle {}: setpoint not written", published);
      ++published;
    }
    loop.wait(20ms);
    while (states.take(st))
      last_state = std::max<long long>(last_state, static_cast<long long>(st.seq()));
    for (const auto& e : loop.drain_events())
      log->info("cycle {}: {} on {} ({})", last_state, runtime::to_string(e.kind), e.topic,
                e.detail);
    if (last_state >= samples - 1) break;  // the plant has run the whole trajectory
  }
  log->info("cycle {}: done, {} setpoints published", last_state, published);
  return 0;
}
