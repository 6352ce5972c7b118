// The drives' torque + PD law (sim/drive_command.h): exact when fresh, the law's feedback on the
// drives' measurement over a miss, the reference interpolated across the horizon, the box.
#include "pkm/sim/drive_command.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

namespace pkm::sim {
namespace {

TorquePdCommand random_command(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> u(-3, 3);
  auto v = [&] {
    JointVector x(n);
    for (int i = 0; i < n; ++i) x[i] = u(rng);
    return x;
  };
  TorquePdCommand c{v(), v(),  v(), v(), v(), v().cwiseAbs() * 300, v().cwiseAbs(), {},
                    {},  0.05, v(), v(), v()};
  c.tau_min = c.tau - v().cwiseAbs();
  c.tau_max = c.tau + v().cwiseAbs();
  return c;
}

TEST(TorquePdCommand, AFreshCommandIsItsEffortBitForBit) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 1000; ++trial) {
    const auto c = random_command(rng, 1 + trial % 6);
    JointVector out;
    EXPECT_FALSE(drive_effort(c, c.q_at, c.q_dot_at, 0.0, out));
    ASSERT_EQ(out.size(), c.tau.size());
    EXPECT_EQ(std::memcmp(out.data(), c.tau.data(), sizeof(double) * out.size()), 0);
  }
}

TEST(TorquePdCommand, TheDrivesRunTheLawsFeedbackOnTheirOwnMeasurement) {
  std::mt19937_64 rng(8);
  auto c = random_command(rng, 3);
  c.tau_min.setConstant(-1e9);
  c.tau_max.setConstant(1e9);
  const JointVector dq = JointVector::Constant(3, 1e-3), dq_dot = JointVector::Constant(3, 0.02);
  JointVector out;
  (void)drive_effort(c, c.q_at + dq, c.q_dot_at + dq_dot, 0.0, out);
  const JointVector expected = c.tau - c.kp.cwiseProduct(dq) - c.kd.cwiseProduct(dq_dot);
  EXPECT_LT((out - expected).norm(), 1e-12 * (1 + expected.norm()));
}

// A quintic reference is reproduced exactly by the quintic Hermite between its two ends; past
// the horizon it is extrapolated to second order from the far end.
TEST(TorquePdCommand, TheReferenceIsInterpolatedAcrossTheHorizonAndExtrapolatedPastIt) {
  const double c0 = 0.3, c1 = -1.2, c2 = 4.0, c3 = -30.0, c4 = 80.0, c5 = 500.0, t = 0.4;
  const auto q = [&](double s) { return c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5)))); };
  const auto qd = [&](double s) {
    return c1 + s * (2 * c2 + s * (3 * c3 + s * (4 * c4 + s * 5 * c5)));
  };
  const auto qdd = [&](double s) { return 2 * c2 + s * (6 * c3 + s * (12 * c4 + s * 20 * c5)); };
  const double h = 0.08;
  const JointVector one = JointVector::Ones(1);
  TorquePdCommand c = TorquePdCommand::torque(JointVector::Zero(1));
  c.qd_dot = one * qd(t);
  c.qd_ddot = one * qdd(t);
  c.horizon_s = h;
  c.qd_delta_h = one * (q(t + h) - q(t));
  c.qd_dot_h = one * qd(t + h);
  c.qd_ddot_h = one * qdd(t + h);
  for (double a = 0; a <= h + 1e-12; a += h / 16) {
    double dq = 0, dq_dot = 0;
    reference_offset(c, 0, a, dq, dq_dot);
    EXPECT_NEAR(dq, q(t + a) - q(t), 1e-12) << a;
    EXPECT_NEAR(dq_dot, qd(t + a) - qd(t), 1e-10) << a;
  }
  const double b = 0.01;
  double dq = 0, dq_dot = 0;
  reference_offset(c, 0, h + b, dq, dq_dot);
  EXPECT_NEAR(dq, q(t + h) - q(t) + qd(t + h) * b + 0.5 * qdd(t + h) * b * b, 1e-12);
  EXPECT_NEAR(dq_dot, qd(t + h) + qdd(t + h) * b - qd(t), 1e-12);
  c.horizon_s = 0;  // no horizon: extrapolated from now
  reference_offset(c, 0, b, dq, dq_dot);
  EXPECT_NEAR(dq, qd(t) * b + 0.5 * qdd(t) * b * b, 1e-12);
  EXPECT_NEAR(dq_dot, qdd(t) * b, 1e-12);
}

TEST(TorquePdCommand, NothingOutsideTheBoxAndNoNaNIsEverApplied) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 1000; ++trial) {
    const auto c = random_command(rng, 4);
    JointVector q = c.q_at, q_dot = c.q_dot_at, out;
    for (int i = 0; i < 4; ++i) q[i] += u(rng), q_dot[i] += 10 * u(rng);
    if (trial % 10 == 0) q[trial % 4] = std::nan("");
    (void)drive_effort(c, q, q_dot, 0.001 * (trial % 150), out);
    for (int i = 0; i < 4; ++i) {
      ASSERT_TRUE(std::isfinite(out[i]));
      EXPECT_GE(out[i], c.tau_min[i]);
      EXPECT_LE(out[i], c.tau_max[i]);
    }
  }
  // A pure torque command holds its torque whatever the measurement does.
  const JointVector tau = JointVector::Constant(2, 1.5);
  JointVector out;
  (void)drive_effort(TorquePdCommand::torque(tau), JointVector::Constant(2, 9),
                     JointVector::Constant(2, -9), 0.04, out);
  EXPECT_EQ(out, tau);
}

}  // namespace
}  // namespace pkm::sim
