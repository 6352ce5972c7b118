// supervisor: forwards the active controller's effort to the plant after the checks that exist
// so far: the robot's effort limits (saturate), NaN/Inf rejection (torque off) and seq freshness.
#include <cmath>

#include <pkm/msg/pkm_msgs.h>

#include "cell_node.h"

using namespace pkm;
using namespace std::chrono_literals;

int main(int argc, char** argv) {
  runtime::NodeLoop loop;
  loop.handle_shutdown_signals();
  const auto o = cell::parse_options(argc, argv, "supervisor", "[--id ACTIVE_CONTROLLER_ID]");
  auto log = cell::make_logger(o.node);
  const auto scenario = scenarios::Scenario::load(o.scenario);
  const auto robot = robots::make_robot(scenario.spec().robot());
  const JointVector limits = robot.effort_limits();
  const int n = robot.num_actuators(), samples = cell::sample_count(scenario);
  const double dt = 1.0 / scenario.rate_hz();
  runtime::Participant participant(
      {o.node, "", "pkm_loopback", o.domain, o.prefix, cell::qos_period(o, dt)});
  runtime::Reader<msg::Effort> efforts(participant, "effort", runtime::TopicKind::kEffort);
  runtime::Writer<msg::Command> commands(participant, "command", runtime::TopicKind::kCommand);
  loop.watch(efforts);
  loop.watch(commands);
  const std::uint64_t id = cell::robot_id(scenario.spec().robot(), o.prefix);
  long long last_seq = -1, rejected = 0, stale = 0;
  msg::Effort effort;
  msg::Command command;
  log->info("cycle 0: active controller '{}'", o.controller_id);
  while (!loop.stopped() && last_seq < samples - 1) {
    loop.wait(5ms);
    while (efforts.take(effort)) {
      if (std::string(effort.controller_id().c_str()) != o.controller_id) continue;  // a shadow
      const auto k = static_cast<long long>(effort.seq());
      if (k == last_seq) {  // the controller answered again: our command may have been lost
        commands.write(command);
        continue;
      }
      if (k < last_seq) {  // stale or out of order: never applied
        ++stale;
        continue;
      }
      if (effort.actuator_count() != n) {  // a controller of another robot: never forwarded
        ++rejected;
        log->error("cycle {}: effort from '{}' has {} actuators, this robot has {}: rejected", k,
                   o.controller_id, effort.actuator_count(), n);
        continue;
      }
      bool finite = true;
      for (int i = 0; i < n && finite; ++i) finite = std::isfinite(effort.tau()[i]);
      command.seq(effort.seq());
      command.state_stamp_ns(effort.state_stamp_ns());
      command.robot_id(id);
      command.actuator_count(static_cast<std::uint16_t>(n));
      command.mode(finite ? msg::MODE_RUN : msg::MODE_TORQUE_OFF);
      for (int i = 0; i < n; ++i)  // the same clamp as the drives: saturate at the limit
        command.tau()[i] = finite ? std::clamp(effort.tau()[i], -limits[i], limits[i]) : 0.0;
      if (!finite) {
        ++rejected;
        log->error("cycle {}: non-finite effort from '{}' rejected, torque off", k,
                   o.controller_id);
      }
      command.supervisor_stamp_ns(cell::now_ns());
      commands.write(command);
      last_seq = k;
    }
    for (const auto& e : loop.drain_events())
      log->info("cycle {}: {} on {} ({})", last_seq, runtime::to_string(e.kind), e.topic, e.detail);
  }
  std::this_thread::sleep_for(200ms);
  log->info("cycle {}: done, rejected {}, stale {}", last_seq, rejected, stale);
  return 0;
}
