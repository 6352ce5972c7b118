// The reference of a cell that stays up: it holds, takes goals queued, replaced from a future
// cycle and cancelled, never changes what was streamed, never steps, refuses what the robot
// cannot do without changing anything, and forgets what is done.
#include "pkm/motions/motion_queue.h"

#include <cmath>

#include <gtest/gtest.h>

#include "pkm/robots/catalogue.h"
#include "pkm/testing/allocation_counter.h"

namespace pkm::motions {
namespace {

constexpr double kRate = 1000.0;

Xyza xyza(double x, double y, double z) {
  return (Xyza() << x, y, z, 0).finished();
}

MotionQueue delta_queue() {
  const auto robot = robots::make_robot("delta");
  return MotionQueue(robot, robot.nominal_parameters(), kRate);
}

Goal goal_to(std::uint64_t id, const Xyza& at, double seconds) {
  Goal g;
  g.id = id;
  g.points = {{at, seconds, {}}};
  return g;
}

trajectory::MotionBounds braking() {
  trajectory::MotionBounds b;
  b.acceleration = 5, b.jerk = 200;
  return b;
}

// No step anywhere in [from, to): each cycle's position moves by its velocity (trapezoid rule),
// velocity by its acceleration, within what a smooth reference allows at 1 kHz.
void expect_no_step(const MotionQueue& q, long long from, long long to) {
  const double dt = 1.0 / kRate;
  for (long long k = from + 1; k < to; ++k) {
    const auto a = q.sample(k - 1), b = q.sample(k);
    const Xyza dx = b.position - a.position - 0.5 * dt * (a.velocity + b.velocity);
    const Xyza dv = b.velocity - a.velocity - 0.5 * dt * (a.acceleration + b.acceleration);
    ASSERT_LT(dx.cwiseAbs().maxCoeff(), 1e-6) << "position step at cycle " << k;
    ASSERT_LT(dv.cwiseAbs().maxCoeff(), 1e-3) << "velocity step at cycle " << k;
  }
}

bool same(const trajectory::CartesianSample& a, const trajectory::CartesianSample& b) {
  return a.time_s == b.time_s && a.position == b.position && a.velocity == b.velocity &&
         a.acceleration == b.acceleration;
}

TEST(MotionQueue, IdleItHoldsItsPoseAtRest) {
  const auto q = delta_queue();
  for (long long k : {0LL, 1000LL, 10'000'000LL}) {
    const auto s = q.sample(k);
    EXPECT_EQ(s.position, Xyza::Zero());
    EXPECT_EQ(s.velocity, Xyza::Zero());
    EXPECT_DOUBLE_EQ(s.time_s, k / kRate);
  }
  EXPECT_EQ(q.rest_from_k(), 0);
}

TEST(MotionQueue, QueuedGoalsRunOneAfterTheOtherEachEndingAtRestOnItsPoint) {
  auto q = delta_queue();
  const auto a = q.submit(goal_to(1, xyza(0.03, 0, 0), 0.5), 100);
  const auto b = q.submit(goal_to(2, xyza(0, 0.03, -0.015), 0.4), 100);
  ASSERT_TRUE(a.accepted) << a.reason;
  ASSERT_TRUE(b.accepted) << b.reason;
  EXPECT_EQ(a.start_k, 100);
  EXPECT_EQ(a.end_k, 600);
  EXPECT_EQ(b.start_k, 600);  // after the first, not at the cycle asked
  EXPECT_EQ(b.end_k, 1000);
  EXPECT_LT((q.sample(600).position - xyza(0.03, 0, 0)).norm(), 1e-12);
  EXPECT_LT((q.sample(1000).position - xyza(0, 0.03, -0.015)).norm(), 1e-12);
  EXPECT_EQ(q.sample(5000).velocity, Xyza::Zero());
  expect_no_step(q, 0, 1200);
  auto states = q.progress(300);
  ASSERT_EQ(states.size(), 2u);
  EXPECT_EQ(states[0].state, GoalState::kActive);
  EXPECT_NEAR(states[0].fraction, 0.4, 1e-12);
  EXPECT_EQ(states[1].state, GoalState::kQueued);
  states = q.progress(1000);
  EXPECT_EQ(states[0].state, GoalState::kSucceeded);
  EXPECT_EQ(states[1].state, GoalState::kSucceeded);
}

TEST(MotionQueue, AReplacementChangesNothingStreamedAndBlendsFromTheRunningReference) {
  auto q = delta_queue();
  ASSERT_TRUE(q.submit(goal_to(1, xyza(0.04, 0, 0), 0.6), 0).accepted);
  ASSERT_TRUE(q.submit(goal_to(2, xyza(0, 0, 0), 0.6), 0).accepted);  // queued: to be replaced
  std::vector<trajectory::CartesianSample> streamed;
  for (long long k = 0; k < 300; ++k) streamed.push_back(q.sample(k));  // streamed up to 299
  const auto before = q.sample(300);
  Goal r = goal_to(3, xyza(-0.02, 0.03, 0), 0.5);
  r.replace = true;
  r.replace_at_k = 250;  // asks for a cycle already streamed: raised to the earliest
  const auto d = q.submit(r, 300);
  ASSERT_TRUE(d.accepted) << d.reason;
  EXPECT_EQ(d.start_k, 300);
  for (long long k = 0; k < 300; ++k) ASSERT_TRUE(same(q.sample(k), streamed[k])) << k;
  const auto at = q.sample(300);  // the running reference, moving: continued exactly
  EXPECT_GT(before.velocity.norm(), 0.01);
  EXPECT_LT((at.position - before.position).norm(), 1e-15);
  EXPECT_LT((at.velocity - before.velocity).norm(), 1e-12);
  EXPECT_LT((at.acceleration - before.acceleration).norm(), 1e-9);
  expect_no_step(q, 0, d.end_k + 100);
  EXPECT_LT((q.sample(d.end_k).position - xyza(-0.02, 0.03, 0)).norm(), 1e-12);
  const auto states = q.progress(d.end_k);
  ASSERT_EQ(states.size(), 3u);
  EXPECT_EQ(states[0].state, GoalState::kReplaced);
  EXPECT_EQ(states[0].end_k, 300);
  EXPECT_EQ(states[1].state, GoalState::kReplaced);  // queued, never ran
  EXPECT_EQ(states[2].state, GoalState::kSucceeded);
  EXPECT_EQ(q.progress(299)[0].state, GoalState::kActive);  // until the replacement's cycle
}

TEST(MotionQueue, ARefusedGoalSaysWhyAndChangesNothing) {
  auto q = delta_queue();
  ASSERT_TRUE(q.submit(goal_to(1, xyza(0.03, 0, 0), 0.5), 0).accepted);
  std::vector<trajectory::CartesianSample> before;
  for (long long k = 0; k < 2000; ++k) before.push_back(q.sample(k));
  const auto far = q.submit(goal_to(2, xyza(0, 0, -2.0), 1.0), 100);  // 2 m below: out of reach
  EXPECT_FALSE(far.accepted);
  EXPECT_NE(far.reason.find("z offset"), std::string::npos) << far.reason;
  EXPECT_NE(far.reason.find("outside the workspace"), std::string::npos) << far.reason;
  Goal fast = goal_to(3, xyza(0.05, 0.05, 0), 0.02);  // 7 cm in 20 ms: beyond the motors
  fast.replace = true;
  const auto too_fast = q.submit(fast, 100);
  EXPECT_FALSE(too_fast.accepted);
  EXPECT_NE(too_fast.reason.find("peak effort"), std::string::npos) << too_fast.reason;
  std::printf("[figure] refused: %s; %s\n", far.reason.c_str(), too_fast.reason.c_str());
  Goal none;
  none.id = 4;
  EXPECT_EQ(q.submit(none, 100).reason, "a goal needs at least one way-point");
  Goal bad = goal_to(5, xyza(0.01, 0, 0), 0);  // neither a duration nor a bound
  EXPECT_FALSE(q.submit(bad, 100).accepted);
  EXPECT_EQ(q.submit(goal_to(1, xyza(0, 0, 0), 0.5), 100).reason,
            "goal 1 is already queued or running");
  for (long long k = 0; k < 2000; ++k) ASSERT_TRUE(same(q.sample(k), before[k])) << k;
  EXPECT_EQ(q.progress(0).size(), 1u);
}

// The supervisor trips at the robot's workspace box: a goal whose path comes closer to its faces
// than the tracking margin is refused before it moves (the Delta's box: z from −20 mm; a pick
// at −19 mm once tripped the supervisor 19 µm past the face, while its goal said succeeded).
TEST(MotionQueue, AGoalComingCloserToTheWorkspacesFacesThanTheMarginIsRefused) {
  auto q = delta_queue();
  const auto edge = q.submit(goal_to(1, xyza(0.01, 0, -0.019), 0.5), 0);
  EXPECT_FALSE(edge.accepted);
  EXPECT_EQ(edge.reason.rfind("at 0.", 0), 0u) << edge.reason;
  EXPECT_NE(edge.reason.find(": z offset -0.01"), std::string::npos) << edge.reason;
  EXPECT_NE(edge.reason.find("m outside the workspace (-0.0180 to 0.0380: the robot's box less a "
                             "0.002 m margin for the tracking)"),
            std::string::npos)
      << edge.reason;
  EXPECT_EQ(q.pieces(), 0u);
  EXPECT_TRUE(q.submit(goal_to(2, xyza(0.01, 0, -0.017), 0.5), 0).accepted);
}

// A stop aborts what was not done; a reset holds where the robot stands, and takes goals again.
TEST(MotionQueue, AnAbortEndsTheGoalsNotDoneAndARestartHoldsWhereTheRobotStands) {
  auto q = delta_queue();
  ASSERT_TRUE(q.submit(goal_to(1, xyza(0.04, 0, 0), 0.5), 0).accepted);
  ASSERT_TRUE(q.submit(goal_to(2, xyza(0, 0, 0), 0.5), 0).accepted);
  q.abort(200);
  const auto p = q.progress(1500);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].state, GoalState::kAborted);
  EXPECT_EQ(p[0].end_k, 200);
  EXPECT_EQ(p[1].state, GoalState::kAborted);
  const Xyza stood = xyza(0.011, 0.0005, -0.0002);  // where the stop brought it
  q.restart(3000, stood);
  for (long long k : {3000LL, 3001LL, 9000LL}) {
    EXPECT_EQ(q.sample(k).position, stood) << k;
    EXPECT_EQ(q.sample(k).velocity.norm(), 0.0) << k;
  }
  EXPECT_EQ(q.rest_from_k(), 3000);
  const auto next = q.submit(goal_to(3, xyza(0, 0, 0), 0.5), 3100);
  ASSERT_TRUE(next.accepted) << next.reason;
  EXPECT_EQ(next.start_k, 3100);
  expect_no_step(q, 3000, 3700);  // from the reset on (before it: the stopped reference)
  EXPECT_LT(q.sample(3600).position.norm(), 1e-12);
}

TEST(MotionQueue, ACancelComesSmoothlyToRestAndCancelsEveryGoalNotDone) {
  auto q = delta_queue();
  ASSERT_TRUE(q.submit(goal_to(1, xyza(0.05, 0, 0), 0.5), 0).accepted);
  ASSERT_TRUE(q.submit(goal_to(2, xyza(0, 0, 0), 0.5), 0).accepted);
  ASSERT_GT(q.sample(250).velocity.norm(), 0.05);  // mid-motion
  const auto d = q.cancel(250, braking());
  ASSERT_TRUE(d.accepted) << d.reason;
  EXPECT_EQ(d.reason, "");
  EXPECT_GT(d.end_k, 250);
  EXPECT_EQ(q.rest_from_k(), d.end_k);
  expect_no_step(q, 0, d.end_k + 200);
  EXPECT_EQ(q.sample(d.end_k).velocity.norm(), 0.0);
  EXPECT_EQ(q.sample(d.end_k + 100000).position, q.sample(d.end_k).position);
  for (const auto& g : q.progress(d.end_k)) EXPECT_EQ(g.state, GoalState::kCanceled) << g.id;
  // Cancelling an idle queue: nothing moves.
  const auto idle = q.cancel(d.end_k + 10, braking());
  EXPECT_TRUE(idle.accepted);
  EXPECT_EQ(q.sample(d.end_k + 20).position, q.sample(d.end_k).position);
}

TEST(MotionQueue, AThousandGoalsLeaveTheQueueAsSmallAsOne) {
  auto q = delta_queue();
  long long k = 0;
  for (std::uint64_t id = 1; id <= 1000; ++id) {
    const double x = (id % 2) ? 0.02 : -0.02;
    const auto d = q.submit(goal_to(id, xyza(x, 0, 0), 0.05), k);
    ASSERT_TRUE(d.accepted) << id << ": " << d.reason;
    k = d.end_k;
    q.forget_before(k - 1);
    ASSERT_LE(q.pieces(), 2u) << id;
    ASSERT_LE(q.progress(k).size(), 2u) << id;
  }
  EXPECT_LT((q.sample(k).position - xyza(-0.02, 0, 0)).norm(), 1e-12);
}

// The trajectory node samples it for every cycle it streams: no allocation (AllocationCounter's
// own positive control is in the trajectory tests).
TEST(MotionQueue, SamplingAllocatesNothing) {
  auto q = delta_queue();
  for (std::uint64_t id = 1; id <= 20; ++id)
    ASSERT_TRUE(q.submit(goal_to(id, xyza(id % 2 ? 0.02 : -0.02, 0, 0), 0.1), 0).accepted);
  double checksum = 0;
  const std::size_t before = pkm::testing::allocation_count();
  for (long long k = 0; k < 3000; ++k) checksum += q.sample(k).position.sum();
  EXPECT_EQ(pkm::testing::allocation_count(), before);
  EXPECT_TRUE(std::isfinite(checksum));
}

}  // namespace
}  // namespace pkm::motions
