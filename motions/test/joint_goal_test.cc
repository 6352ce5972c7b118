// Joint-space way-points become the poses their joints give, on every robot of the catalogue;
// joints that are no configuration of the robot are refused, naming the point.
#include "pkm/motions/joint_goal.h"

#include <gtest/gtest.h>

#include "pkm/robots/catalogue.h"

namespace pkm::motions {
namespace {

TEST(JointGoal, JointPositionsBecomeThePosesTheyGiveOnEveryRobot) {
  for (const auto name : robots::robot_names()) {
    const auto robot = robots::make_robot(name);
    // Offsets from home of a few centimetres (and a few degrees of α where the robot has it).
    const std::vector<Xyza> offsets = {(Xyza() << 0.02, -0.01, -0.015, 0.05).finished(),
                                       (Xyza() << -0.015, 0.02, 0.01, -0.04).finished()};
    std::vector<JointGoalPoint> points;
    for (const auto& o : offsets) {
      Xyza kept = Xyza::Zero();
      for (int a = 0; a < 4; ++a)
        if (robot.axis_index(static_cast<robots::Axis>(a)) >= 0) kept[a] = o[a];
      points.push_back({robot.inverse_geometry(robot.pose_from_offset(kept)), 0.5, {}});
    }
    const auto task = task_space_points(robot, points, robot.home_pose());
    ASSERT_EQ(task.size(), 2u) << name;
    for (std::size_t i = 0; i < task.size(); ++i) {
      const PoseVector X = robot.pose_from_offset(task[i].offset);
      EXPECT_LT((robot.inverse_geometry(X) - points[i].q).cwiseAbs().maxCoeff(), 1e-10)
          << name << " point " << i + 1;
      EXPECT_EQ(task[i].duration_s, 0.5);
    }
  }
}

TEST(JointGoal, JointsThatAreNoConfigurationAreRefusedNamingThePoint) {
  const auto delta = robots::make_robot("delta");
  const JointVector home_q = delta.inverse_geometry(delta.home_pose());
  auto refusal = [&](const robots::ParallelRobot& robot, std::vector<JointGoalPoint> points) {
    try {
      (void)task_space_points(robot, points, robot.home_pose());
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  JointVector two(2);
  two << 0.1, 0.2;
  EXPECT_EQ(refusal(delta, {{home_q, 1, {}}, {two, 1, {}}}),
            "point 2: expected 3 joint positions (one per actuator of delta), got 2");
  JointVector nan = home_q;
  nan[1] = std::nan("");
  EXPECT_EQ(refusal(delta, {{nan, 1, {}}}), "point 1: a joint position is not finite");
  JointVector far = home_q;
  far.setConstant(3.0);  // every arm folded up past its reach
  EXPECT_NE(refusal(delta, {{far, 1, {}}})
                .find("point 1: the joint positions are no "
                      "configuration of delta (forward geometry: "),
            std::string::npos);
  // A redundantly actuated robot: one actuator moved alone leaves its closure.
  const auto dual_v = robots::make_robot("dual_v");
  ASSERT_TRUE(dual_v.is_redundant());
  JointVector off = dual_v.inverse_geometry(dual_v.home_pose());
  off[0] += 0.05;
  EXPECT_NE(refusal(dual_v, {{off, 1, {}}})
                .find("point 1: the joint positions are no "
                      "configuration of dual_v"),
            std::string::npos);
}

}  // namespace
}  // namespace pkm::motions
