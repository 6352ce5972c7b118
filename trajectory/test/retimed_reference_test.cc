// RetimedReference: the reference a reset re-enters. What the header promises, checked with
// numbers: the past unchanged, the re-entry starting at rest on the pose given and meeting the
// paused motion in position, velocity and acceleration, then the paused motion itself; nested
// resumes; derivatives consistent with the positions; no allocation per sample.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>

#include "pkm/testing/allocation_counter.h"
#include "pkm/trajectory/builtin.h"
#include "pkm/trajectory/repeated.h"
#include "pkm/trajectory/retimed_reference.h"

namespace pkm::trajectory {
namespace {

constexpr double kDt = 0.001;

class RetimedReferenceTest : public ::testing::Test {
 protected:
  // 40 s of pick and place (a 1.2 s cycle): in motion most of the time.
  std::unique_ptr<Trajectory> trajectory_ =
      std::make_unique<Repeated>(make_builtin("delta_pick_and_place"), 40.0);
  RetimedReference reference_{*trajectory_, kDt};
  Xyza from_{0.01, -0.02, 0.005, 0.0};
};

TEST_F(RetimedReferenceTest, WithoutAResumeItIsTheTrajectory) {
  EXPECT_EQ(reference_.segment(), 0);
  for (long long k : {0LL, 1LL, 777LL, 2500LL}) {
    const auto a = reference_.sample(k), b = trajectory_->sample(k * kDt);
    EXPECT_EQ(a.position, b.position) << k;
    EXPECT_EQ(a.velocity, b.velocity) << k;
    EXPECT_DOUBLE_EQ(a.time_s, k * kDt);
  }
}

TEST_F(RetimedReferenceTest, ReEntersFromRestOntoTheStartOfTheInterruptedMotion) {
  const long long P = 1100, R = 1900, N = 500;
  ASSERT_GT(trajectory_->sample(P * kDt).velocity.norm(), 0.1) << "pick a pause in motion";
  reference_.resume(P, R, N, from_);
  EXPECT_EQ(reference_.segment(), 1);
  // The interrupted motion started at the last standstill before the pause (the pick and place
  // rests every 0.3 s).
  const long long P0 = reference_.reentry_target();
  EXPECT_LE(P0, P);
  EXPECT_GT(P0, P - 300);
  const auto rest = trajectory_->sample(P0 * kDt);
  EXPECT_LT(rest.velocity.norm(), 1e-9) << "the rest itself, not a slow sample near it";
  // The past is unchanged.
  EXPECT_EQ(reference_.sample(R - 1).position, trajectory_->sample((R - 1) * kDt).position);
  // The re-entry starts at rest on the pose given ...
  const auto start = reference_.sample(R);
  EXPECT_NEAR((start.position - from_).norm(), 0.0, 1e-15);
  EXPECT_NEAR(start.velocity.norm(), 0.0, 1e-15);
  EXPECT_NEAR(start.acceleration.norm(), 0.0, 1e-15);
  // ... ends on the standstill in position, velocity and acceleration ...
  const auto end = reference_.sample(R + N);
  EXPECT_NEAR((end.position - rest.position).norm(), 0.0, 1e-12);
  EXPECT_NEAR((end.velocity - rest.velocity).norm(), 0.0, 1e-12);
  EXPECT_NEAR((end.acceleration - rest.acceleration).norm(), 0.0, 1e-9);
  // ... without overshoot: every axis stays between its two ends ...
  for (long long k = R; k <= R + N; ++k)
    for (int a = 0; a < 4; ++a) {
      const double lo = std::min(from_[a], rest.position[a]),
                   hi = std::max(from_[a], rest.position[a]);
      ASSERT_GE(reference_.sample(k).position[a], lo - 1e-6) << k << " axis " << a;
      ASSERT_LE(reference_.sample(k).position[a], hi + 1e-6) << k << " axis " << a;
    }
  // ... and the interrupted motion follows, from its start.
  for (long long j : {1LL, 10LL, 400LL}) {
    const auto a = reference_.sample(R + N + j), b = trajectory_->sample((P0 + j) * kDt);
    EXPECT_EQ(a.position, b.position) << j;
    EXPECT_EQ(a.velocity, b.velocity) << j;
  }
  // Inside the re-entry, the derivatives are those of the positions (central differences: an
  // error of h²/6 · jerk, ~1e-5 of the speeds here).
  for (long long k = R + 1; k < R + N; k += 37) {
    const auto m = reference_.sample(k - 1), c = reference_.sample(k), p = reference_.sample(k + 1);
    EXPECT_NEAR(((p.position - m.position) / (2 * kDt) - c.velocity).norm(), 0.0, 1e-4) << k;
    EXPECT_NEAR(((p.velocity - m.velocity) / (2 * kDt) - c.acceleration).norm(), 0.0, 5e-3) << k;
  }
}

TEST_F(RetimedReferenceTest, AStopDuringAReEntryRepeatsTheReEntry) {
  reference_.resume(1000, 1500, 400, from_);
  RetimedReference one(*trajectory_, kDt);
  one.resume(1000, 1500, 400, from_);
  // Stopped inside the first re-entry: the motion it interrupted started at its standstill, the
  // resume cycle 1500.
  const Xyza from2 = from_ + Xyza(0.002, 0.0, 0.0, 0.0);
  reference_.resume(1700, 2100, 300, from2);
  EXPECT_EQ(reference_.segment(), 2);
  EXPECT_EQ(reference_.reentry_target(), 1500);
  EXPECT_NEAR((reference_.sample(2100).position - from2).norm(), 0.0, 1e-15);
  EXPECT_NEAR((reference_.sample(2400).position - from_).norm(), 0.0, 1e-12);
  // Then the first re-entry again, and the trajectory after it.
  for (long long j : {1LL, 50LL, 399LL, 400LL, 430LL})
    EXPECT_EQ(reference_.sample(2400 + j).position, one.sample(1500 + j).position) << j;
}

TEST_F(RetimedReferenceTest, RefusesResumesThatDoNotDescribeOne) {
  EXPECT_THROW(reference_.resume(500, 400, 100, from_), std::invalid_argument);  // pause after
  EXPECT_THROW(reference_.resume(400, 500, 0, from_), std::invalid_argument);
  EXPECT_THROW(reference_.resume(400, 500, 10, Xyza::Constant(std::nan(""))),
               std::invalid_argument);
  reference_.resume(400, 500, 10, from_);
  EXPECT_THROW(reference_.resume(450, 500, 10, from_), std::invalid_argument);  // not after
  EXPECT_EQ(reference_.segment(), 1);
}

TEST_F(RetimedReferenceTest, SamplingAllocatesNothing) {
  for (int i = 0; i < 5; ++i) reference_.resume(1000 + 600 * i, 1300 + 600 * i, 200, from_);
  const std::size_t before = pkm::testing::allocation_count();
  double sum = 0;
  for (long long k = 0; k < 5000; ++k) sum += reference_.sample(k).position[0];
  EXPECT_EQ(pkm::testing::allocation_count(), before);
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
}  // namespace pkm::trajectory

namespace pkm::trajectory {
namespace {

// A stop in the last cycles of a move, once it is slower than kStandstillSpeed but not yet at
// rest: that sample is its own last standstill (the walk back finds nothing slower before it),
// and the re-entry meets it C² — so the reference at the re-entry's end moves at that sample's
// speed, below kStandstillSpeed but not 0. A system test that expected 1e-6 there failed so in
// the clean-clone suite (paused at cycle 1349, a cycle before a dwell: 4.7e-4 m/s).
TEST(RetimedReferenceEdges, AStopAtTheEndOfAMoveReEntersOntoItsStandstillSpeed) {
  const auto trajectory = std::make_unique<Repeated>(make_builtin("delta_pick_and_place"), 40.0);
  RetimedReference reference(*trajectory, kDt);
  auto speed = [&](long long k) { return trajectory->sample(k * kDt).velocity.norm(); };
  long long P = -1;  // decelerating, already below the standstill speed, not at rest
  for (long long k = 1; k < 5000 && P < 0; ++k)
    if (speed(k) > 0 && speed(k) < RetimedReference::kStandstillSpeed && speed(k - 1) > speed(k))
      P = k;
  ASSERT_GT(P, 0);
  reference.resume(P, P + 800, 500, Xyza(0.01, -0.02, 0.005, 0.0));
  EXPECT_EQ(reference.reentry_target(), P);
  const double at_end = reference.sample(P + 800 + 500).velocity.norm();
  EXPECT_GT(at_end, 0.0);
  EXPECT_LT(at_end, RetimedReference::kStandstillSpeed);
  EXPECT_NEAR(at_end, speed(P), 1e-12);
}

}  // namespace
}  // namespace pkm::trajectory
