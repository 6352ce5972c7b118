#include "pkm/references/joint_reference.h"

#include <cmath>
#include <sstream>

namespace pkm::references {

using robots::GeometryStatus;

namespace {
PoseVector select_axes(const robots::ParallelRobot& robot, const Xyza& v) noexcept {
  PoseVector out(robot.num_dof());
  for (int a = 0; a < 4; ++a)
    if (const int j = robot.axis_index(static_cast<robots::Axis>(a)); j >= 0) out[j] = v[a];
  return out;
}

std::string describe_point(const Xyza& p) {
  std::ostringstream s;
  s << "(x " << p[0] * 1e3 << " mm, y " << p[1] * 1e3 << " mm, z " << p[2] * 1e3 << " mm, α "
    << p[3] * 180.0 / M_PI << "°)";
  return s.str();
}
}  // namespace

GeometryStatus joint_reference(const robots::ParallelRobot& robot,
                               const trajectory::CartesianSample& sample, JointReference& out,
                               robots::Kinematics& k) noexcept {
  out.time_s = sample.time_s;
  out.X = robot.home_pose() + select_axes(robot, sample.position);
  out.X_dot = select_axes(robot, sample.velocity);
  out.X_ddot = select_axes(robot, sample.acceleration);
  if (auto s = robot.try_kinematics_from_pose(out.X, out.X_dot, k); s != GeometryStatus::kOk)
    return s;
  out.q = k.q;
  out.q_dot = k.q_dot;
  out.q_ddot.noalias() = k.Jm * out.X_ddot + k.Jm_dot * out.X_dot;
  return GeometryStatus::kOk;
}

ParameterVector parameters_with_payload(const robots::ParallelRobot& robot, ParameterVector phi,
                                        double mass_kg, double inertia_kgm2) {
  const auto& d = robot.description();
  phi[d.platform_mass_parameter] += mass_kg;
  if (d.platform_inertia_parameter >= 0) phi[d.platform_inertia_parameter] += inertia_kgm2;
  return phi;
}

namespace {
// The joint rates within the actuators' stated velocity limits (robot file: velocity_limit > 0).
bool within_velocity_limits(const robots::ParallelRobot& robot, const JointVector& q_dot,
                            const std::string& where, FeasibilityReport& r) {
  const auto& chains = robot.description().chains;
  for (int i = 0; i < robot.num_actuators(); ++i) {
    const double limit = chains[static_cast<std::size_t>(i)].velocity_limit;
    if (limit > 0 && std::abs(q_dot[i]) > limit) {
      r.failure = where + ": actuator " + std::to_string(i) + " at " +
                  std::to_string(std::abs(q_dot[i])) + ", over its velocity limit " +
                  std::to_string(limit);
      return false;
    }
  }
  return true;
}
}  // namespace

FeasibilityReport check_feasibility(const robots::ParallelRobot& robot,
                                    const trajectory::Trajectory& trajectory,
                                    const ParameterVector& phi, double rate_hz,
                                    const FeasibilityLimits& limits) {
  FeasibilityReport r;
  r.peak_effort = JointVector::Zero(robot.num_actuators());
  const JointVector effort_limit = robot.effort_limits();
  auto judge = [&](const PoseVector& X, const std::string& where) -> bool {
    JointVector q;
    if (auto s = robot.try_inverse_geometry(X, q); s != GeometryStatus::kOk) {
      r.failure = where + ": " + std::string(robots::to_string(s));
      return false;
    }
    const auto c = robot.conditioning(X);
    r.worst_condition_number = std::max(r.worst_condition_number, c.condition_number);
    r.min_transmission = std::min(r.min_transmission, c.min_transmission);
    r.min_closure_margin = std::min(r.min_closure_margin, c.min_closure_margin);
    if (c.condition_number > limits.max_condition_number) {
      r.failure = where + ": condition number " + std::to_string(c.condition_number) + " > " +
                  std::to_string(limits.max_condition_number);
      return false;
    }
    if (c.min_transmission < limits.min_transmission) {
      r.failure = where + ": transmission " + std::to_string(c.min_transmission) + " < " +
                  std::to_string(limits.min_transmission);
      return false;
    }
    return true;
  };
  // Key points first, so an infeasible way-point is named by its index before any sampling.
  const auto points = trajectory.key_points();
  for (std::size_t i = 0; i < points.size(); ++i) {
    PoseVector X;
    try {
      X = robot.pose_from_offset(points[i]);
    } catch (const robots::RobotError& e) {
      r.failure =
          "key point " + std::to_string(i) + " " + describe_point(points[i]) + ": " + e.what();
      return r;
    }
    if (!judge(X, "key point " + std::to_string(i) + " " + describe_point(points[i]))) return r;
  }
  const double dt = 1.0 / rate_hz;
  const int steps = static_cast<int>(std::floor(trajectory.duration_s() / dt + 1e-9));
  JointReference ref;
  robots::Kinematics k;
  JointVector effort;
  for (int i = 0; i <= steps; ++i) {
    const auto sample = trajectory.sample(i * dt);
    const std::string where =
        "t = " + std::to_string(sample.time_s) + " s " + describe_point(sample.position);
    if (auto s = joint_reference(robot, sample, ref, k); s != GeometryStatus::kOk) {
      r.failure = where + ": " + std::string(robots::to_string(s));
      return r;
    }
    if (i % 10 == 0 && !judge(ref.X, where)) return r;  // SVD every 10th sample: ≥ 500 Hz
    if (!within_velocity_limits(robot, ref.q_dot, where, r)) return r;
    robot.inverse_dynamics(k, ref.q_ddot, phi, effort);
    r.peak_effort = r.peak_effort.cwiseMax(effort.cwiseAbs());
    ++r.samples;
  }
  r.peak_effort_ratio = r.peak_effort.cwiseQuotient(effort_limit).maxCoeff();
  if (r.peak_effort_ratio > limits.max_effort_ratio) {
    r.failure = "peak effort " + std::to_string(r.peak_effort_ratio * 100.0) + " % of the limit";
    return r;
  }
  r.feasible = true;
  return r;
}

std::vector<ThesisTrajectory> thesis_trajectories() {
  return {
      {"delta", "delta_pick_and_place", 0.0, 0.0},
      {"delta", "delta_pick_and_place", 0.12, 0.0},
      {"dual_v", "D.1", 0.5, 6.25e-4},
      {"dual_v", "D.2", 0.5, 6.25e-4},
      {"veloce", "D.3", 0.0, 0.0},
      {"arrow", "D.4", 0.0, 0.0},
  };
}

const char* thesis_trajectory_for(std::string_view robot) {
  for (const auto& t : thesis_trajectories())
    if (t.robot == robot) return t.trajectory;
  return nullptr;
}

}  // namespace pkm::references
