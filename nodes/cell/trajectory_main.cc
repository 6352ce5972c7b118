// trajectory: streams the scenario's setpoints (index, time, Cartesian sample, joint references)
// ahead of the plant, at most a window ahead of the last state seen.
#include <pkm/msg/pkm_msgs.h>

#include "cell_node.h"

using namespace pkm;
using namespace std::chrono_literals;

int main(int argc, char** argv) {
  cell::Node node(argc, argv, config::TRAJECTORY, "trajectory");
  auto& log = node.log();
  auto& loop = node.loop();
  const auto& scenario = node.scenario();
  const auto trajectory = scenario.make_trajectory();
  const auto model = robots::make_robot(scenario.spec().robot());
  const int n = model.num_actuators(), samples = node.samples();
  const double dt = node.dt();
  runtime::Writer<msg::Setpoint> setpoints(node.participant(), "setpoint",
                                           runtime::TopicKind::kSetpoint);
  runtime::Reader<msg::JointState> states(node.participant(), "state", runtime::TopicKind::kState);
  loop.watch(states);
  long long last_state = -1;
  int published = 0;
  references::JointReference ref;
  robots::Kinematics k;
  msg::Setpoint sp;
  msg::JointState st;
  log.info("cycle 0: streaming {} samples of {} at {} Hz", samples, trajectory->name(),
           scenario.rate_hz());
  node.set_state(msg::NODE_RUNNING, std::string(trajectory->name()));
  while (!loop.stopped()) {
    while (published < samples && published <= last_state + runtime::kSetpointWindow) {
      const auto s = trajectory->sample(published * dt);
      sp.index(static_cast<std::uint64_t>(published));
      sp.time_s(s.time_s);
      sp.robot_id(node.robot_id());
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
      if (!setpoints.write(sp)) log.warn("cycle {}: setpoint not written", published);
      ++published;
    }
    loop.wait(20ms);
    while (states.take(st))
      last_state = std::max<long long>(last_state, static_cast<long long>(st.seq()));
    node.set_cycle(static_cast<std::uint64_t>(published), last_state);
    (void)node.poll();
    if (last_state >= samples - 1) break;  // the plant has run the whole trajectory
  }
  node.set_state(msg::NODE_STOPPED, "published " + std::to_string(published));
  log.info("cycle {}: done, {} setpoints published", last_state, published);
  return 0;
}
