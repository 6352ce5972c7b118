#pragma once
// Joint-space way-points as the task-space ones a MotionQueue plans. Each point's actuated joint
// positions q (one per actuator) become the pose they put the platform in — the robot's forward
// geometry, from the previous point's pose (so a point stays in the assembly mode the robot is
// in) — and keep their timing. The path between way-points is then planned in task space: the
// reference a cell streams is a pose (Setpoint.xd), and a redundantly actuated robot's joints
// (Dual-V, ARROW) are tied by its closure, so a straight line in joint space between two of its
// configurations leaves them; the poses define a path every robot can follow.
#include <vector>

#include "pkm/robots/parallel_robot.h"
#include "pkm/trajectory/goal_path.h"

namespace pkm::motions {

struct JointGoalPoint {
  JointVector q;  ///< one position per actuator (rad or m)
  double duration_s = 0;
  trajectory::MotionBounds bounds;  ///< on the platform's motion, as a task-space point's
};

/// The task-space way-points of `points`, the first found from pose `from`. Throws
/// std::invalid_argument naming the point (1-based) and why: wrong number of joints, a position
/// not finite, or joints that are no configuration of the robot (forward geometry fails: out of
/// reach, singular, or — redundant robots — positions its closure does not allow).
std::vector<trajectory::GoalPoint> task_space_points(const robots::ParallelRobot& robot,
                                                     const std::vector<JointGoalPoint>& points,
                                                     const PoseVector& from);

}  // namespace pkm::motions
