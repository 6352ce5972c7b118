// Every spec §5 trajectory on its robot: reachable at every key point and every control-rate
// sample, away from singularity, and within the actuator limits at the thesis timing and payload.
#include <cstdio>

#include <gtest/gtest.h>

#include "pkm/references/joint_reference.h"
#include "pkm/robots/catalogue.h"
#include "pkm/trajectory/builtin.h"
#include "pkm/trajectory/goal_path.h"
#include "pkm/trajectory/quintic_sequence.h"

namespace pkm::references {
void PrintTo(const ThesisTrajectory& t, std::ostream* os) {
  *os << t.robot << " " << t.trajectory << " payload " << t.payload_kg << " kg";
}
namespace {

using Case = ThesisTrajectory;

class TrajectoryFeasibility : public ::testing::TestWithParam<Case> {};

TEST_P(TrajectoryFeasibility, ReachableWellConditionedWithinEffortLimits) {
  const Case& c = GetParam();
  const robots::ParallelRobot robot = robots::make_robot(c.robot);
  const auto trajectory = trajectory::make_builtin(c.trajectory);
  const ParameterVector phi = parameters_with_payload(robot, robot.nominal_parameters(),
                                                      c.payload_kg, c.payload_inertia_kgm2);
  FeasibilityLimits limits;  // κ ≤ 20, transmission ≥ 0.2, effort ≤ 100 % of the limit
  const FeasibilityReport r =
      check_feasibility(robot, *trajectory, phi, robot.description().control_rate_hz, limits);
  std::printf(
      "[figure] %s %s payload %.3f kg: samples %d, worst κ %.2f, min transmission %.3f, "
      "min closure margin %.3f, peak effort %.1f %% of limit\n",
      c.robot, c.trajectory, c.payload_kg, r.samples, r.worst_condition_number, r.min_transmission,
      r.min_closure_margin, 100.0 * r.peak_effort_ratio);
  EXPECT_TRUE(r.feasible) << r.failure;
  EXPECT_GT(r.samples, 1000);
  EXPECT_LT(r.peak_effort_ratio, 1.0);
  EXPECT_GT(r.peak_effort_ratio, 0.0);
}

INSTANTIATE_TEST_SUITE_P(ThesisTrajectories, TrajectoryFeasibility,
                         ::testing::ValuesIn(thesis_trajectories()), [](const auto& param_info) {
                           std::string name = std::string(param_info.param.robot) + "_" +
                                              param_info.param.trajectory +
                                              (param_info.param.payload_kg > 0 ? "_payload" : "");
                           for (char& ch : name)
                             if (ch == '.') ch = '_';
                           return name;
                         });

TEST(Feasibility, InfeasibleWayPointIsNamedByIndexBeforeAnyMotion) {
  const robots::ParallelRobot robot = robots::make_robot("delta");
  std::vector<trajectory::Waypoint> points(3);
  points[0].offset = Xyza::Zero();
  points[1].offset = Xyza(0.0, 0.0, -2.0, 0.0);  // 2 m below home: out of reach
  points[2].offset = Xyza::Zero();
  for (auto& p : points) p.segment_time_s = 0.5;
  const trajectory::QuinticSequence seq(points, "too_deep");
  const auto r = check_feasibility(robot, seq, robot.nominal_parameters(), 1000.0);
  EXPECT_FALSE(r.feasible);
  EXPECT_NE(r.failure.find("key point 1"), std::string::npos) << r.failure;
  EXPECT_NE(r.failure.find("unreachable"), std::string::npos) << r.failure;
  EXPECT_EQ(r.samples, 0);  // reported before sampling the motion
}

TEST(Feasibility, EffortLimitIsEnforced) {
  const robots::ParallelRobot robot = robots::make_robot("delta");
  const auto trajectory = trajectory::make_builtin("delta_pick_and_place");
  FeasibilityLimits tight;
  tight.max_effort_ratio = 0.01;
  const auto r = check_feasibility(robot, *trajectory, robot.nominal_parameters(), 1000.0, tight);
  EXPECT_FALSE(r.feasible);
  EXPECT_NE(r.failure.find("peak effort"), std::string::npos) << r.failure;
}

TEST(JointReference, RatesMatchFiniteDifferencesOfPositions) {
  for (const char* name : {"veloce", "arrow", "dual_v"}) {
    const robots::ParallelRobot robot = robots::make_robot(name);
    const auto trajectory = trajectory::make_builtin(
        std::string(name) == "veloce" ? "D.3" : (std::string(name) == "arrow" ? "D.4" : "D.1"));
    const double h = 1e-5;
    JointReference r, rp, rm;
    robots::Kinematics k;
    double worst = 0;
    for (double t = 0.13; t < trajectory->duration_s() - 0.1; t += 0.1) {
      ASSERT_EQ(joint_reference(robot, trajectory->sample(t), r, k), robots::GeometryStatus::kOk);
      ASSERT_EQ(joint_reference(robot, trajectory->sample(t + h), rp, k),
                robots::GeometryStatus::kOk);
      ASSERT_EQ(joint_reference(robot, trajectory->sample(t - h), rm, k),
                robots::GeometryStatus::kOk);
      const JointVector v_fd = (rp.q - rm.q) / (2 * h), a_fd = (rp.q_dot - rm.q_dot) / (2 * h);
      worst = std::max(worst, (v_fd - r.q_dot).norm() / std::max(1e-3, r.q_dot.norm()));
      worst = std::max(worst, (a_fd - r.q_ddot).norm() / std::max(1e-2, r.q_ddot.norm()));
    }
    EXPECT_LT(worst, 1e-5) << name;
  }
}

}  // namespace
}  // namespace pkm::references

namespace pkm::references {
namespace {

// Issue 29: a goal from the application is checked whole before it is taken — reachable
// everywhere, conditioned, within the actuators' efforts and stated velocities by the robot's
// model — and refused with the reason otherwise.
trajectory::GoalPath goal_to(const Xyza& to, double duration_s) {
  return trajectory::GoalPath(trajectory::CartesianSample{}, {{to, duration_s, {}}}, "goal");
}

TEST(GoalFeasibility, AReachableGoalWithinTheActuatorsIsAccepted) {
  const auto robot = robots::make_robot("delta");
  const auto r = check_feasibility(robot, goal_to(Xyza(0.04, -0.03, 0.01, 0), 0.4),
                                   robot.nominal_parameters(), 1000.0);
  EXPECT_TRUE(r.feasible) << r.failure;
  EXPECT_GT(r.samples, 400);
}

TEST(GoalFeasibility, AnUnreachableGoalIsRefusedNamingItsPoint) {
  const auto robot = robots::make_robot("delta");
  const auto r = check_feasibility(robot, goal_to(Xyza(0.0, 0.0, -0.5, 0), 1.0),
                                   robot.nominal_parameters(), 1000.0);
  EXPECT_FALSE(r.feasible);
  EXPECT_NE(r.failure.find("key point 1"), std::string::npos) << r.failure;
  EXPECT_NE(r.failure.find("unreachable"), std::string::npos) << r.failure;
}

TEST(GoalFeasibility, AGoalThatNeedsMoreEffortThanTheActuatorsHaveIsRefused) {
  const auto robot = robots::make_robot("delta");
  // 10 cm in 30 ms: peak acceleration (10/√3)·0.1/0.03² ≈ 640 m/s².
  const auto r = check_feasibility(robot, goal_to(Xyza(0.1, 0.0, 0.0, 0), 0.03),
                                   robot.nominal_parameters(), 1000.0);
  EXPECT_FALSE(r.feasible);
  EXPECT_NE(r.failure.find("peak effort"), std::string::npos) << r.failure;
  EXPECT_GT(r.peak_effort_ratio, 1.0);
}

TEST(GoalFeasibility, ARobotsStatedVelocityLimitIsKept) {
  auto d = robots::robot_description("delta");
  for (auto& c : d.chains) c.velocity_limit = 2.0;  // rad/s
  const robots::ParallelRobot robot(d);
  const auto slow = check_feasibility(robot, goal_to(Xyza(0.04, 0.0, 0.0, 0), 0.6),
                                      robot.nominal_parameters(), 1000.0);
  EXPECT_TRUE(slow.feasible) << slow.failure;
  const auto fast = check_feasibility(robot, goal_to(Xyza(0.04, 0.0, 0.0, 0), 0.1),
                                      robot.nominal_parameters(), 1000.0);
  EXPECT_FALSE(fast.feasible);
  EXPECT_NE(fast.failure.find("over its velocity limit 2.0"), std::string::npos) << fast.failure;
}

}  // namespace
}  // namespace pkm::references
