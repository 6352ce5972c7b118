// Goals from an application: no step in the reference when one is taken mid-motion, every
// segment within its bounds, each way-point reached at rest, and a cancel that comes to rest
// within its bounds — checked by sampling, and by finite differences of the positions.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "pkm/trajectory/goal_path.h"
#include "pkm/trajectory/quintic_sequence.h"

namespace pkm::trajectory {
namespace {

Xyza xyza(double x, double y, double z, double alpha = 0) {
  return (Xyza() << x, y, z, alpha).finished();
}

CartesianSample moving() {  // a reference mid-motion
  CartesianSample s;
  s.position = xyza(0.02, -0.01, 0.005, 0.1);
  s.velocity = xyza(0.4, 0.2, -0.1, 0.5);
  s.acceleration = xyza(-2.0, 1.0, 0.5, -1.0);
  return s;
}

MotionBounds bounds() {
  MotionBounds b;
  b.velocity = 0.5, b.acceleration = 5, b.jerk = 200;
  b.angular_velocity = 1, b.angular_acceleration = 10, b.angular_jerk = 400;
  return b;
}

TEST(GoalPath, TakenMidMotionItContinuesTheReferenceWithNoStep) {
  const auto now = moving();
  const GoalPath path(now, {{xyza(0.05, 0.03, -0.01, -0.2), 0, bounds()}});
  const auto s = path.sample(0.0);
  EXPECT_LT((s.position - now.position).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((s.velocity - now.velocity).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((s.acceleration - now.acceleration).cwiseAbs().maxCoeff(), 1e-9);
  // Velocity and acceleration are the derivatives of the positions (central differences).
  const double h = 1e-6;
  for (double t : {0.01, path.duration_s() / 2, path.duration_s() * 0.9}) {
    const Xyza v = (path.sample(t + h).position - path.sample(t - h).position) / (2 * h);
    const Xyza a = (path.sample(t + h).velocity - path.sample(t - h).velocity) / (2 * h);
    EXPECT_LT((v - path.sample(t).velocity).cwiseAbs().maxCoeff(), 1e-6) << t;
    EXPECT_LT((a - path.sample(t).acceleration).cwiseAbs().maxCoeff(), 1e-4) << t;
  }
}

TEST(GoalPath, EverySegmentKeepsItsBoundsAndEndsAtRestOnItsPoint) {
  const auto b = bounds();
  const GoalPath path(moving(), {{xyza(0.05, 0.03, -0.01, -0.2), 0, b},
                                 {xyza(-0.04, 0.0, 0.02, 0.3), 0, b},
                                 {xyza(-0.04, 0.0, 0.02, 0.3), 0.25, {}}});
  double peak_v = 0, peak_a = 0, peak_w = 0;
  for (double t = 0; t < path.arrival_time_s(1); t += 1e-4) {
    const auto s = path.sample(t);
    peak_v = std::max(peak_v, s.velocity.head<3>().cwiseAbs().maxCoeff());
    peak_a = std::max(peak_a, s.acceleration.head<3>().cwiseAbs().maxCoeff());
    peak_w = std::max(peak_w, std::abs(s.velocity[3]));
  }
  EXPECT_LE(peak_v, b.velocity * (1 + 1e-6));
  EXPECT_LE(peak_a, b.acceleration * (1 + 1e-6));
  EXPECT_LE(peak_w, b.angular_velocity * (1 + 1e-6));
  // A bound sets the time (within the 2 % steps of its search), not a slower guess.
  EXPECT_GT(std::max({peak_v / b.velocity, peak_a / b.acceleration, peak_w / b.angular_velocity}),
            0.9);
  for (std::size_t i = 0; i < path.size(); ++i) {
    const auto at = path.sample(path.arrival_time_s(i));
    EXPECT_LT(at.velocity.cwiseAbs().maxCoeff(), 1e-9) << i;
  }
  EXPECT_EQ(path.sample(1e9).position, xyza(-0.04, 0.0, 0.02, 0.3));
  EXPECT_DOUBLE_EQ(path.arrival_time_s(2) - path.arrival_time_s(1), 0.25);  // its own duration
}

// From rest, a timed segment is the thesis's quintic (QuinticSequence) to rounding.
TEST(GoalPath, FromRestATimedSegmentIsTheThesissQuintic) {
  CartesianSample rest;
  const Xyza to = xyza(0.03, -0.02, 0.01, 0.2);
  const GoalPath goal(rest, {{to, 0.4, {}}});
  const QuinticSequence thesis({{Xyza::Zero(), 0}, {to, 0.4}});
  for (double t = 0; t <= 0.4; t += 0.01)
    EXPECT_LT((goal.sample(t).position - thesis.sample(t).position).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(GoalPath, ACancelComesToRestWithinItsBoundsAndMakesNoStep) {
  const auto now = moving();
  MotionBounds braking;
  braking.acceleration = 8, braking.jerk = 400, braking.angular_acceleration = 20;
  const GoalPath stop = stop_path(now, braking);
  EXPECT_LT((stop.sample(0).velocity - now.velocity).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(stop.duration_s(), 0.5);
  double peak_a = 0;
  for (double t = 0; t <= stop.duration_s(); t += 1e-4) {
    peak_a = std::max(peak_a, stop.sample(t).acceleration.head<3>().cwiseAbs().maxCoeff());
    // It only brakes: no axis turns back.
    for (int axis = 0; axis < 4; ++axis)
      EXPECT_GE(stop.sample(t).velocity[axis] * now.velocity[axis], -1e-12) << t;
  }
  EXPECT_LE(peak_a, braking.acceleration * (1 + 1e-6));
  EXPECT_LT(stop.sample(stop.duration_s()).velocity.cwiseAbs().maxCoeff(), 1e-9);
}

TEST(GoalPath, AGoalThatIsNoGoalIsRefusedNamingThePoint) {
  CartesianSample rest;
  auto refusal = [&](std::vector<GoalPoint> points) -> std::string {
    try {
      (void)GoalPath(rest, std::move(points), "g");
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(refusal({}), "g: expected at least one way-point");
  EXPECT_EQ(refusal({{xyza(0.01, 0, 0), 0.2, {}}, {xyza(0.02, 0, 0), 0, {}}}),
            "g, way-point 1: expected a duration > 0 or bounds on its motion");
  EXPECT_EQ(refusal({{xyza(NAN, 0, 0), 0.2, {}}}), "g, way-point 0: a coordinate is not finite");
  MotionBounds negative;
  negative.velocity = -1;
  EXPECT_EQ(refusal({{xyza(0.01, 0, 0), 0, negative}}), "g, way-point 0: expected bounds ≥ 0");
}

}  // namespace
}  // namespace pkm::trajectory
