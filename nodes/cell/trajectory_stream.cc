#include "trajectory_stream.h"

#include <algorithm>

namespace pkm::cell {

TrajectoryStream::TrajectoryStream(const trajectory::Trajectory& trajectory,
                                   const robots::ParallelRobot& robot, double dt, long long samples,
                                   std::uint64_t robot_id)
    : robot_(robot),
      reference_(trajectory, dt),
      samples_(samples),
      robot_id_(robot_id),
      batcher_(robot_id) {}

msg::Setpoint TrajectoryStream::setpoint(long long k) const {
  const auto s = reference_.sample(k);
  msg::Setpoint sp;
  sp.index(static_cast<std::uint64_t>(k));
  sp.robot_id(robot_id_);
  sp.actuator_count(static_cast<std::uint16_t>(robot_.num_actuators()));
  sp.flags(k == samples_ - 1 ? msg::SETPOINT_FLAG_LAST : 0);
  sp.segment(segment_);
  encode(s, sp);
  references::JointReference ref;
  robots::Kinematics kinematics;
  if (references::joint_reference(robot_, s, ref, kinematics) == robots::GeometryStatus::kOk)
    for (int i = 0; i < robot_.num_actuators(); ++i) {
      sp.qd()[i] = ref.q[i];
      sp.qd_dot()[i] = ref.q_dot[i];
      sp.qd_ddot()[i] = ref.q_ddot[i];
    }
  return sp;
}

Xyza TrajectoryStream::reset_pose(const msg::Resume& resume) const {
  PoseVector X = robot_.home_pose();
  for (int i = 0; i < std::min<int>(resume.pose_count(), static_cast<int>(X.size())); ++i)
    X[i] = resume.x_from()[i];
  return robot_.offset_from_pose(X);
}

void TrajectoryStream::resume(const msg::Resume& resume) {
  const auto at = static_cast<long long>(resume.resume_seq());
  reference_.resume(static_cast<long long>(resume.pause_seq()), at,
                    static_cast<long long>(resume.reentry_cycles()), reset_pose(resume));
  restream(resume);
}

void TrajectoryStream::restream(const msg::Resume& resume) {
  segment_ = resume.segment();
  published_ = std::min(published_, static_cast<long long>(resume.resume_seq()));
}

}  // namespace pkm::cell
