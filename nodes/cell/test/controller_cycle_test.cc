// The controller node's cycle without DDS: the effort it publishes is ControllerSide's, with the
// law's PD gains and the reference (now and a horizon ahead) for the drives; a new reference
// segment restarts the law.
#include "controller_cycle.h"

#include <gtest/gtest.h>

#include "pkm/controllers/registry.h"
#include "pkm/references/joint_reference.h"
#include "pkm/robots/catalogue.h"
#include "pkm/trajectory/builtin.h"

namespace pkm::cell {
namespace {

std::unique_ptr<controllers::Controller> rise(const robots::ParallelRobot& robot) {
  return controllers::make_controller(
      "rise", robot, {{"alpha1", {40.0}}, {"ks", {2.0}}, {"alpha2", {10.0}}, {"beta", {0.1}}});
}

JointVector joints_of(const robots::ParallelRobot& robot, const trajectory::CartesianSample& s) {
  references::JointReference ref;
  robots::Kinematics k;
  EXPECT_EQ(references::joint_reference(robot, s, ref, k), robots::GeometryStatus::kOk);
  return ref.q;
}

TEST(ControllerCycle, ItsEffortIsTheLawsWithWhatTheDrivesNeed) {
  const auto robot = robots::make_robot("delta");
  const double dt = 1e-3;
  const sim::SensorActuatorRealism drives;  // torque + PD, horizon 0.08 s
  ControllerCycle cycle(rise(robot), dt, drives);
  sim::ControllerSide reference_side(rise(robot), dt);
  ASSERT_EQ(cycle.horizon_cycles(), 80);
  const auto traj = trajectory::make_builtin("delta_pick_and_place");
  msg::Effort effort;
  JointVector tau;
  for (long long k = 0; k < 50; ++k) {
    const auto setpoint = traj->sample(k * dt), ahead = traj->sample((k + 80) * dt);
    msg::JointState st;
    st.seq(static_cast<std::uint64_t>(k));
    st.flags(msg::STATE_FLAG_TORQUE_ON);
    const JointVector q =
        joints_of(robot, setpoint) + JointVector::Constant(3, 1e-3 * std::sin(0.1 * k));
    for (int i = 0; i < 3; ++i) st.q()[i] = q[i], st.qdot()[i] = 0.0;
    bool restarted = true;
    ASSERT_TRUE(cycle.answer(st, setpoint, &ahead, 0, false, effort, restarted));
    EXPECT_FALSE(restarted);
    ASSERT_EQ(reference_side.step(k * dt, q, JointVector::Zero(3), setpoint, {}, tau),
              robots::GeometryStatus::kOk);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(effort.tau()[i], tau[i]) << k;
      EXPECT_EQ(effort.kp()[i], reference_side.law().drive_stiffness()[i]);
      EXPECT_EQ(effort.kd()[i], reference_side.law().drive_damping()[i]);
      EXPECT_EQ(effort.qd_dot()[i], reference_side.reference().q_dot[i]);
    }
    // The law's estimates (here RISE's e2_norm), in its diagnostics' order.
    const auto diagnostics = reference_side.law().diagnostics();
    ASSERT_EQ(effort.estimate_count(), diagnostics.size());
    ASSERT_GT(diagnostics.size(), 0u);
    for (std::size_t i = 0; i < diagnostics.size(); ++i)
      EXPECT_EQ(effort.estimates()[i], diagnostics[i].value) << diagnostics[i].name;
    if (k > 0) {
      EXPECT_GT(effort.estimates()[0], 0.0) << "e2 is not zero off the reference";
    }
    EXPECT_EQ(effort.seq(), static_cast<std::uint64_t>(k));
    EXPECT_TRUE(effort.ready());
    EXPECT_DOUBLE_EQ(effort.horizon_s(), 0.08);
  }
  EXPECT_GT(effort.kp()[0], 0.0);
  // Without the setpoint ahead: no horizon (the drives extrapolate).
  msg::JointState st;
  st.seq(50);
  bool restarted = false;
  ASSERT_TRUE(cycle.answer(st, traj->sample(0.05), nullptr, 0, false, effort, restarted));
  EXPECT_EQ(effort.horizon_s(), 0.0);
  // A new segment restarts the law: its effort is a fresh law's on the same input.
  for (int i = 0; i < 3; ++i) st.q()[i] = joints_of(robot, traj->sample(0.05))[i] + 2e-3;
  ASSERT_TRUE(cycle.answer(st, traj->sample(0.05), nullptr, 1, false, effort, restarted));
  EXPECT_TRUE(restarted);
  EXPECT_EQ(effort.segment(), 1u);
  ControllerCycle fresh(rise(robot), dt, drives);
  msg::Effort fresh_effort;
  ASSERT_TRUE(fresh.answer(st, traj->sample(0.05), nullptr, 1, false, fresh_effort, restarted));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(effort.tau()[i], fresh_effort.tau()[i]);
  // Corrupted joints: no kinematics, not ready.
  EXPECT_FALSE(cycle.answer(st, traj->sample(0.05), nullptr, 1, true, effort, restarted));
  EXPECT_FALSE(effort.ready());
}

}  // namespace
}  // namespace pkm::cell
