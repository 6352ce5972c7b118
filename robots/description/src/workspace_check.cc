// The workspace check of a robot description: a grid over its box of offsets from home, at each
// pose the closure (IK), the FK∘IK round trip, the conditioning and the mass matrix.
#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Eigenvalues>

#include "pkm/robots/parallel_robot.h"
#include "pkm/robots/robot_file.h"

namespace pkm::robots {
namespace {

// 5 values per axis the box spans (its ends, halfway, home), 1 where it does not.
std::vector<Xyza> grid(const RobotDescription& d) {
  std::vector<std::vector<double>> values(4);
  for (int a = 0; a < 4; ++a) {
    const double lo = d.workspace_min[a], hi = d.workspace_max[a];
    values[a] =
        lo == hi ? std::vector<double>{lo} : std::vector<double>{lo, lo / 2, 0.0, hi / 2, hi};
  }
  std::vector<Xyza> out;
  for (double x : values[0])
    for (double y : values[1])
      for (double z : values[2])
        for (double alpha : values[3]) out.push_back((Xyza() << x, y, z, alpha).finished());
  return out;
}

[[noreturn]] void refuse(const Xyza& offset, const std::string& what) {
  char at[160];
  std::snprintf(at, sizeof at, "at offset (%.4g, %.4g, %.4g m, %.4g rad) from home: ", offset[0],
                offset[1], offset[2], offset[3]);
  throw RobotError(at + what);
}

// FK from home back to X (the assembly mode the robot is in), and how far off it lands.
double round_trip(const ParallelRobot& robot, const PoseVector& X, const JointVector& q,
                  const Xyza& offset) {
  PoseVector back;
  if (const auto s = robot.try_forward_geometry(q, robot.home_pose(), back);
      s != GeometryStatus::kOk)
    refuse(offset, "forward geometry from home fails (" + std::string(to_string(s)) + ")");
  return (back - X).cwiseAbs().maxCoeff();
}

double smallest_mass_eigenvalue(const ParallelRobot& robot, const PoseVector& X) {
  const Kinematics k = robot.kinematics_from_pose(X, PoseVector::Zero(X.size()));
  JointMatrix M, C;
  JointVector G;
  robot.joint_space_model(k, robot.nominal_parameters(), M, C, G);
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues().minCoeff();
}

}  // namespace

WorkspaceReport check_workspace(const RobotDescription& d) {
  const ParallelRobot robot(d);
  WorkspaceReport r;
  r.min_mass_eigenvalue = INFINITY;
  for (const Xyza& offset : grid(d)) {
    const PoseVector X = robot.pose_from_offset(offset);
    JointVector q;
    if (const auto s = robot.try_inverse_geometry(X, q); s != GeometryStatus::kOk)
      refuse(offset, "the robot cannot reach it (" + std::string(to_string(s)) + ")");
    const double off = round_trip(robot, X, q, offset);
    if (off > 1e-9)
      refuse(offset, "FK∘IK lands " + std::to_string(off) + " away (another assembly)");
    const auto c = robot.conditioning(X);
    if (!(c.condition_number <= d.max_condition_number))
      refuse(offset, "the Jacobian is ill conditioned: κ = " + std::to_string(c.condition_number) +
                         " > " + std::to_string(d.max_condition_number) +
                         " (max_condition_number)");
    if (!(c.min_transmission >= d.min_transmission))
      refuse(offset, "a chain transmits poorly: " + std::to_string(c.min_transmission) + " < " +
                         std::to_string(d.min_transmission) + " (min_transmission)");
    const double eig = smallest_mass_eigenvalue(robot, X);
    if (!(eig > 0))
      refuse(offset, "the mass matrix is not positive definite (smallest eigenvalue " +
                         std::to_string(eig) + ")");
    ++r.poses;
    r.worst_condition = std::max(r.worst_condition, c.condition_number);
    r.min_transmission = std::min(r.min_transmission, c.min_transmission);
    r.max_round_trip = std::max(r.max_round_trip, off);
    r.min_mass_eigenvalue = std::min(r.min_mass_eigenvalue, eig);
  }
  return r;
}

}  // namespace pkm::robots
