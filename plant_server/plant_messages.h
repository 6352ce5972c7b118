#pragma once
// The plant's messages and the drive-bridge seam's types, one into the other (no DDS I/O): what
// plant_server's main copies between its topics and its drives.
#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include <pkm/msg/pkm_msgs.h>

#include "pkm/plant_server/cycle_record.h"
#include "pkm/plant_server/drive_bridge.h"

namespace pkm::plant_server {

// The status word goes out as the state's flags, bit for bit.
static_assert(kStatusSimulated == msg::STATE_FLAG_SIMULATED &&
              kStatusTorqueOn == msg::STATE_FLAG_TORQUE_ON &&
              kStatusBrakesOn == msg::STATE_FLAG_BRAKES_ON &&
              kStatusCommandHeld == msg::STATE_FLAG_COMMAND_HELD &&
              kStatusDriveFault == msg::STATE_FLAG_DRIVE_FAULT &&
              kStatusSaturated == msg::STATE_FLAG_SATURATED);

/// The state messages of robot `id` (n actuators, m pose DOF), with the drives' status word.
inline msg::JointState make_state(std::uint64_t id, int n, int m, std::uint32_t status_word) {
  msg::JointState st;
  st.robot_id(id);
  st.actuator_count(static_cast<std::uint16_t>(n));
  st.pose_count(static_cast<std::uint16_t>(m));
  st.flags(status_word);
  return st;
}

/// The state of cycle k at time t (its flags: the status word, set apart).
inline void to_state(long long k, double t, const Encoders& e, msg::JointState& st) {
  st.seq(static_cast<std::uint64_t>(k));
  st.sim_time_s(t);
  Eigen::Map<Eigen::VectorXd>(st.q().data(), e.q.size()) = e.q;
  Eigen::Map<Eigen::VectorXd>(st.qdot().data(), e.q_dot.size()) = e.q_dot;
  Eigen::Map<Eigen::VectorXd>(st.x().data(), e.X.size()) = e.X;
}

/// The command answers state k of robot `id` (n actuators): any other is never applied.
inline bool answers(const msg::Command& c, long long k, std::uint64_t id, int n) {
  return c.seq() == static_cast<std::uint64_t>(k) && c.robot_id() == id && c.actuator_count() == n;
}

inline DriveCommand to_drive_command(const msg::Command& c, int n) {
  using V = Eigen::Map<const Eigen::VectorXd>;
  return {
      c.mode() == msg::MODE_RUN, (c.control() & msg::COMMAND_CONTROL_FAULT_RESET) != 0,
      (c.control() & msg::COMMAND_CONTROL_SATURATED) != 0, 0,
      sim::TorquePdCommand{V(c.tau().data(), n), V(c.q_at().data(), n), V(c.qdot_at().data(), n),
                           V(c.qd_dot().data(), n), V(c.qd_ddot().data(), n), V(c.kp().data(), n),
                           V(c.kd().data(), n), V(c.tau_min().data(), n), V(c.tau_max().data(), n),
                           c.horizon_s(), V(c.qd_delta_h().data(), n), V(c.qd_dot_h().data(), n),
                           V(c.qd_ddot_h().data(), n)}};
}

/// The drives' report of the cycle just applied, as the next state carries it.
inline void to_state_report(std::uint32_t status_word, const AppliedEffort& applied,
                            msg::JointState& st) {
  st.flags(status_word);
  Eigen::Map<Eigen::VectorXd>(st.applied().data(), applied.applied.size()) = applied.applied;
}

/// The run's result as it leaves the plant (topic `result`, what pkmctl reports).
inline msg::RunResult to_result(const RunTotals& r, std::uint64_t id, std::int64_t stamp_ns) {
  msg::RunResult m;
  m.robot_id(id);
  m.stamp_ns(stamp_ns);
  m.samples(r.samples);
  m.rmse_translation_mm(r.rmse_translation_mm);
  m.rmse_rotation_deg(r.rmse_rotation_deg);
  m.rmse_joint(r.rmse_joint);
  m.missed_commands(r.missed_commands);
  m.clock_slips(r.clock_slips);
  m.slipped_ms(r.slipped_ms);
  m.latency_count(r.latency.count);
  m.latency_median_us(r.latency.median_us);
  m.latency_p99_us(r.latency.p99_us);
  m.latency_p999_us(r.latency.p999_us);
  m.latency_max_us(r.latency.max_us);
  m.fault(r.fault);
  return m;
}

/// What the plant waits for before its first cycle (the realtime clock starts there), from the
/// nodes' statuses: the supervisor ready, every controller of the graph holding its first
/// window of setpoints (ready, running or standby), and every logger recording (running: its
/// readers matched every writer of the loop — a recording from cycle 0). A controller still taking
/// its setpoint backlog when the clock starts competes with the loop for its CPU: in realtime at
/// 500 Hz on a 2-core host, 90 % of the first 200 commands missed, and a stalled start never
/// recovered.
class StartGate {
 public:
  StartGate(std::string supervisor, const std::vector<std::string>& controllers,
            const std::vector<std::string>& loggers = {})
      : supervisor_(std::move(supervisor)) {
    for (const auto& c : controllers) controllers_.emplace_back(c, msg::NODE_STARTING);
    for (const auto& l : loggers) loggers_.emplace_back(l, msg::NODE_STARTING);
  }
  void on_status(const msg::NodeStatus& s) {
    if (supervisor_ == s.node().c_str()) supervisor_state_ = s.state();
    for (auto* nodes : {&controllers_, &loggers_})
      for (auto& [name, state] : *nodes)
        if (name == s.node().c_str()) state = s.state();
  }
  bool open() const { return waiting_for().empty(); }
  /// Who the plant still waits for ("" when none).
  std::string waiting_for() const {
    std::string who = ready(supervisor_state_) ? "" : "supervisor '" + supervisor_ + "'";
    for (const auto& [name, state] : controllers_)
      if (!ready(state)) who += (who.empty() ? "controller '" : ", controller '") + name + "'";
    for (const auto& [name, state] : loggers_)
      if (state != msg::NODE_RUNNING) who += (who.empty() ? "logger '" : ", logger '") + name + "'";
    return who;
  }

 private:
  static bool ready(msg::NodeState s) {
    return s == msg::NODE_READY || s == msg::NODE_RUNNING || s == msg::NODE_STANDBY;
  }
  std::string supervisor_;
  msg::NodeState supervisor_state_ = msg::NODE_STARTING;
  std::vector<std::pair<std::string, msg::NodeState>> controllers_, loggers_;
};

/// The event reason of a torque-off notice.
inline msg::EventReason reason_of(DriveNotice::Kind kind) {
  switch (kind) {
    case DriveNotice::Kind::kSupervisorLost:
      return msg::REASON_LIVELINESS_LOST;
    case DriveNotice::Kind::kCommandTimeout:
      return msg::REASON_COMMAND_TIMEOUT;
    case DriveNotice::Kind::kForeignWriter:
      return msg::REASON_INTERNAL_ERROR;
    default:
      return msg::REASON_NONE;  // log lines
  }
}

}  // namespace pkm::plant_server
