// my_pd loaded as the cell loads it: at rest on its reference it gives exactly the gravity
// torques of the robot's model; a position error adds Kp times it.
#include <gtest/gtest.h>
#include <pkm/controllers/plugin_loader.h>
#include <pkm/controllers/registry.h>
#include <pkm/robots/catalogue.h>

namespace {

using namespace pkm;

TEST(MyPd, AtRestOnItsReferenceItHoldsGravityAndAnErrorAddsKpTimesIt) {
  const auto robot = robots::make_robot("delta");
  auto law =
      controllers::make_controller("my_pd", robot, {{"kp", {40.0}}, {"kd", {1.5}}}, MY_PD_PLUGIN);
  references::JointReference ref;
  const robots::Kinematics at_home =
      robot.kinematics_from_pose(robot.home_pose(), PoseVector::Zero(3));
  ref.q = at_home.q;
  ref.q_dot = at_home.q_dot;
  ref.q_ddot = JointVector::Zero(3);
  JointMatrix M, C;
  JointVector G;
  robot.joint_space_model(at_home, robot.nominal_parameters(), M, C, G);
  JointVector effort;
  controllers::ControlInput in{0.0, &at_home.q, &at_home.q_dot, &at_home, &ref, &at_home};
  ASSERT_EQ(law->step(in, 1e-3, effort), controllers::StepResult::kOk);
  EXPECT_LT((effort - G).norm(), 1e-12);
  ref.q[0] += 0.01;  // the reference 10 mrad ahead on joint 1
  ASSERT_EQ(law->step(in, 1e-3, effort), controllers::StepResult::kOk);
  EXPECT_NEAR(effort[0] - G[0], 40.0 * 0.01, 1e-12);
}

}  // namespace
