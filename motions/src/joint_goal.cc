#include "pkm/motions/joint_goal.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace pkm::motions {
namespace {
// Joints given by an application are rounded: 1 µrad (or 1 µm) is far below any drive's
// resolution and far above the forward geometry's residual (1e-12).
constexpr double kClosureTolerance = 1e-6;
}  // namespace

std::vector<trajectory::GoalPoint> task_space_points(const robots::ParallelRobot& robot,
                                                     const std::vector<JointGoalPoint>& points,
                                                     const PoseVector& from) {
  std::vector<trajectory::GoalPoint> out;
  out.reserve(points.size());
  PoseVector guess = from;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    const std::string where = "point " + std::to_string(i + 1) + ": ";
    if (p.q.size() != robot.num_actuators())
      throw std::invalid_argument(where + "expected " + std::to_string(robot.num_actuators()) +
                                  " joint positions (one per actuator of " + robot.name() +
                                  "), got " + std::to_string(p.q.size()));
    if (!p.q.allFinite()) throw std::invalid_argument(where + "a joint position is not finite");
    PoseVector X;
    const auto status = robot.try_forward_geometry(p.q, guess, X);
    if (status != robots::GeometryStatus::kOk)
      throw std::invalid_argument(
          where + "the joint positions are no configuration of " + robot.name() +
          " (forward geometry: " + std::string(robots::to_string(status)) + ")");
    // A redundant robot's forward geometry is a least-squares fit: joints its closure does not
    // allow still give a pose. Its joints must be the ones given.
    JointVector q_back;
    if (robot.try_inverse_geometry(X, q_back) != robots::GeometryStatus::kOk)
      q_back = JointVector::Constant(p.q.size(), std::nan(""));
    Eigen::Index worst = 0;
    const double gap = (q_back - p.q).cwiseAbs().maxCoeff(&worst);
    if (!(gap <= kClosureTolerance)) {
      char what[96];
      std::snprintf(what, sizeof what, " (joint %d is %.3g off its closure)",
                    static_cast<int>(worst) + 1, gap);
      throw std::invalid_argument(where + "the joint positions are no configuration of " +
                                  robot.name() + what);
    }
    out.push_back({robot.offset_from_pose(X), p.duration_s, p.bounds});
    guess = X;
  }
  return out;
}

}  // namespace pkm::motions
