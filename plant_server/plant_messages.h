#pragma once
// The plant's messages and the drive-bridge seam's types, one into the other (no DDS I/O): what
// plant_server's main copies between its topics and its drives.
#include <Eigen/Core>

#include <pkm/msg/pkm_msgs.h>

#include "pkm/plant_server/cycle_record.h"
#include "pkm/plant_server/drive_bridge.h"

namespace pkm::plant_server {

// The status word goes out as the state's flags, bit for bit.
static_assert(kStatusSimulated == msg::STATE_FLAG_SIMULATED &&
              kStatusTorqueOn == msg::STATE_FLAG_TORQUE_ON &&
              kStatusBrakesOn == msg::STATE_FLAG_BRAKES_ON &&
              kStatusCommandHeld == msg::STATE_FLAG_COMMAND_HELD &&
              kStatusDriveFault == msg::STATE_FLAG_DRIVE_FAULT);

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
  return {c.mode() == msg::MODE_RUN, (c.control() & msg::COMMAND_CONTROL_FAULT_RESET) != 0,
          Eigen::Map<const Eigen::VectorXd>(c.tau().data(), n)};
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
  m.fault(r.fault);
  return m;
}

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
