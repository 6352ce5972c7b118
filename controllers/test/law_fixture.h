#pragma once
// One instant of a robot's motion for a law's unit test: the reference 0.37 s into the robot's
// thesis trajectory, the measured joints 1 mrad off it, both kinematics evaluated.
#include <string_view>

#include "pkm/controllers/controller.h"
#include "pkm/references/joint_reference.h"
#include "pkm/robots/catalogue.h"
#include "pkm/trajectory/builtin.h"

namespace pkm::controllers {

struct LawFixture {
  explicit LawFixture(std::string_view robot_name) : robot(robots::make_robot(robot_name)) {
    const auto traj =
        trajectory::make_builtin(robot_name == "delta" ? "delta_pick_and_place" : "D.4");
    (void)references::joint_reference(robot, traj->sample(0.37), ref, desired);
    q = ref.q + JointVector::Constant(robot.num_actuators(), 1e-3);
    q_dot = ref.q_dot;
    (void)robot.try_kinematics_from_joints(q, q_dot, ref.X, measured);
  }
  ControlInput input(double t) { return {t, &q, &q_dot, &measured, &ref, &desired}; }
  robots::ParallelRobot robot;
  references::JointReference ref;
  robots::Kinematics desired, measured;
  JointVector q, q_dot;
};

}  // namespace pkm::controllers
