// Tests of the safety supervisor's limit checks (limits.h): one test per promise, on every robot
// of the catalogue, with the offending value and the broken limit read back from each verdict.
// Suites are instantiated as "limits" so that `ctest -R limits` selects them.
#include "pkm/supervisor/limits.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "pkm/robots/catalogue.h"
#include "pkm/testing/allocation_counter.h"

namespace pkm::supervisor {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool all_zero(const JointVector& v, int n) {
  return v.size() == n && (v.array() == 0.0).all();
}

/// A moving state inside the verified workspace of the robot and the effort the model asks for
/// there (inverse dynamics, projected: no internal force), prepared once per test.
class LimitCheckerTest : public ::testing::TestWithParam<std::string_view> {
 protected:
  LimitCheckerTest()
      : robot_(robots::make_robot(GetParam())),
        dt_(1.0 / robot_.description().control_rate_hz),
        n_(robot_.num_actuators()),
        m_(robot_.num_dof()) {
    const auto& d = robot_.description();
    X_ = robot_.pose_from_offset(0.3 * d.workspace_max);  // off home on every axis it has
    X_dot_ = PoseVector::Constant(m_, 0.1);               // 0.1 m/s, 0.1 rad/s
    k_ = robot_.kinematics_from_pose(X_, X_dot_);
    q_ = k_.q;
    q_dot_ = k_.q_dot;
    const PoseVector X_ddot = PoseVector::Constant(m_, 1.0);
    const JointVector q_ddot = k_.Jm * X_ddot + k_.Jm_dot * X_dot_;
    JointVector model_effort;
    robot_.inverse_dynamics(k_, q_ddot, robot_.nominal_parameters(), model_effort);
    robot_.internal_force_projector(k_, R_);
    internal_projector_ = JointMatrix::Identity(n_, n_) - R_;
    // As a projecting controller sends it, Γ* = RΓ [4.48]: the actuator-inertia term Ia q̈ of
    // the model is not in the range of Jm on a redundant robot (Ia is not a multiple of I).
    tau_ = R_ * model_effort;
    effort_max_ = robot_.effort_limits();
  }

  LimitChecker make(const Limits& limits) const { return LimitChecker(robot_, limits, dt_); }
  /// A checker that has seen the prepared state with `seq`.
  LimitChecker make_after_state(const Limits& limits, std::uint64_t seq) const {
    LimitChecker c = make(limits);
    const CheckResult& r = c.check_state(seq, q_, q_dot_, X_);
    EXPECT_FALSE(r.tripped) << "the prepared state must pass";
    return c;
  }
  std::string construction_error(const Limits& limits, double dt) const {
    try {
      const LimitChecker c(robot_, limits, dt);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "(no error)";
  }

  robots::ParallelRobot robot_;
  double dt_;
  int n_, m_;
  PoseVector X_, X_dot_;
  robots::Kinematics k_;
  JointVector q_, q_dot_, tau_, effort_max_;
  JointMatrix R_, internal_projector_;
};

TEST_P(LimitCheckerTest, CleanCycleLeavesTheEffortUntouched) {
  ASSERT_LT((tau_.cwiseAbs().array() / effort_max_.array()).maxCoeff(), 0.5)
      << "the prepared effort must be well within the limits";
  LimitChecker c = make(default_limits(robot_));
  const CheckResult& s = c.check_state(7, q_, q_dot_, X_);
  EXPECT_EQ(s.count, 0);
  EXPECT_FALSE(s.tripped);
  EXPECT_EQ(s.geometry, robots::GeometryStatus::kOk);
  EXPECT_TRUE(c.has_kinematics());
  JointVector out;
  const CheckResult& e = c.check_effort(7, tau_, out);
  EXPECT_EQ(e.count, 0);
  EXPECT_FALSE(e.tripped);
  EXPECT_FALSE(e.modified);
  EXPECT_TRUE(out == tau_) << "a clean effort is passed through bit for bit";
  EXPECT_LT(e.internal_force_in, 1e-9 * tau_.norm()) << "a projected effort has no internal force";
}

TEST_P(LimitCheckerTest, DefaultLimitsFollowTheRobotDescription) {
  const Limits l = default_limits(robot_);
  EXPECT_TRUE(l.effort_max == robot_.effort_limits());
  EXPECT_EQ(l.effort_action, Action::kSaturate);
  for (int i = 0; i < n_; ++i) {
    EXPECT_EQ(l.q_min[i], robot_.description().chains[i].joint_min) << i;
    EXPECT_EQ(l.q_max[i], robot_.description().chains[i].joint_max) << i;
    EXPECT_EQ(l.effort_rate_max[i], kInf) << i;
    EXPECT_EQ(l.q_dot_max[i], kInf) << i;
  }
  ASSERT_EQ(l.workspace.shape, Workspace::Shape::kBox);
  const Eigen::Vector3d home = robot_.platform_position(robot_.home_pose());
  EXPECT_TRUE((l.workspace.box_min.array() <= home.array()).all() &&
              (home.array() <= l.workspace.box_max.array()).all());
  EXPECT_FALSE(l.project_internal_forces);
  EXPECT_EQ(l.internal_force_norm_max, kInf);
  EXPECT_EQ(l.internal_force_component_max, kInf);
}

TEST_P(LimitCheckerTest, EffortAboveTheLimitIsSaturatedToIt) {
  LimitChecker c = make_after_state(default_limits(robot_), 1);
  JointVector tau = tau_;
  tau[0] = -2.0 * effort_max_[0];
  tau[1] = 1.5 * effort_max_[1];
  JointVector out;
  const CheckResult& r = c.check_effort(1, tau, out);
  EXPECT_FALSE(r.tripped);
  EXPECT_TRUE(r.modified);
  ASSERT_EQ(r.count, 2);
  EXPECT_EQ(r.verdicts[0].check, Check::kEffortLimit);
  EXPECT_EQ(r.verdicts[0].actuator, 0);
  EXPECT_EQ(r.verdicts[0].value, -2.0 * effort_max_[0]);
  EXPECT_EQ(r.verdicts[0].limit, effort_max_[0]);
  EXPECT_FALSE(r.verdicts[0].tripped);
  EXPECT_EQ(r.verdicts[1].actuator, 1);
  EXPECT_EQ(r.verdicts[1].value, 1.5 * effort_max_[1]);
  EXPECT_EQ(out[0], -effort_max_[0]);
  EXPECT_EQ(out[1], effort_max_[1]);
  for (int i = 2; i < n_; ++i) EXPECT_EQ(out[i], tau_[i]) << "actuator " << i;
}

TEST_P(LimitCheckerTest, EffortAboveTheLimitTripsWhenConfigured) {
  Limits l = default_limits(robot_);
  l.effort_action = Action::kTrip;
  LimitChecker c = make_after_state(l, 1);
  JointVector tau = tau_;
  tau[n_ - 1] = 1.01 * effort_max_[n_ - 1];
  JointVector out;
  const CheckResult& r = c.check_effort(1, tau, out);
  EXPECT_TRUE(r.tripped);
  EXPECT_FALSE(r.rejected);
  EXPECT_TRUE(all_zero(out, n_));
  ASSERT_EQ(r.count, 1);
  EXPECT_EQ(r.first_trip, 0);
  EXPECT_EQ(r.verdicts[0].check, Check::kEffortLimit);
  EXPECT_EQ(r.verdicts[0].actuator, n_ - 1);
  EXPECT_EQ(r.verdicts[0].value, tau[n_ - 1]);
  EXPECT_EQ(r.verdicts[0].limit, effort_max_[n_ - 1]);
  EXPECT_TRUE(r.verdicts[0].tripped);
}

TEST_P(LimitCheckerTest, RateLimitSaturatesTheChange) {
  Limits l = default_limits(robot_);
  l.effort_rate_max = 0.01 * effort_max_ / dt_;  // 1 % of the limit per sample
  LimitChecker c = make_after_state(l, 1);
  JointVector out;
  ASSERT_EQ(c.check_effort(1, tau_, out).count, 0) << "first effort: no last output yet";
  JointVector tau = tau_;
  tau[2] += 0.05 * effort_max_[2];
  const CheckResult& r = c.check_effort(1, tau, out);
  EXPECT_FALSE(r.tripped);
  ASSERT_EQ(r.count, 1);
  EXPECT_EQ(r.verdicts[0].check, Check::kEffortRate);
  EXPECT_EQ(r.verdicts[0].actuator, 2);
  EXPECT_NEAR(r.verdicts[0].value, 0.05 * effort_max_[2] / dt_, 1e-9 * effort_max_[2] / dt_);
  EXPECT_EQ(r.verdicts[0].limit, l.effort_rate_max[2]);
  const double step = l.effort_rate_max[2] * dt_;
  EXPECT_LE(std::abs(out[2] - tau_[2]), step);
  EXPECT_NEAR(out[2] - tau_[2], step, 1e-12 * effort_max_[2]) << "limited to the step, not less";
  for (int i = 0; i < n_; ++i)
    if (i != 2) {
      EXPECT_EQ(out[i], tau_[i]) << "actuator " << i;
    }
}

TEST_P(LimitCheckerTest, RateLimitTripsWhenConfiguredAndTheTripZeroesTheReference) {
  Limits l = default_limits(robot_);
  l.effort_rate_max = 0.01 * effort_max_ / dt_;
  l.effort_rate_action = Action::kTrip;
  LimitChecker c = make_after_state(l, 1);
  JointVector out;
  ASSERT_FALSE(c.check_effort(1, tau_, out).tripped);
  JointVector tau = tau_;
  tau[0] -= 0.02 * effort_max_[0];
  const CheckResult& r = c.check_effort(1, tau, out);
  EXPECT_TRUE(r.tripped);
  EXPECT_TRUE(all_zero(out, n_));
  ASSERT_EQ(r.count, 1);
  EXPECT_EQ(r.verdicts[0].check, Check::kEffortRate);
  EXPECT_EQ(r.verdicts[0].actuator, 0);
  EXPECT_NEAR(r.verdicts[0].value, -0.02 * effort_max_[0] / dt_, 1e-9 * effort_max_[0] / dt_);
  EXPECT_TRUE(r.verdicts[0].tripped);
  // After the trip the last output is the zero that `out` said to apply.
  EXPECT_TRUE(c.has_last_output());
  EXPECT_TRUE(all_zero(c.last_output(), n_));
}

TEST_P(LimitCheckerTest, RateLimitContinuesFromSetLastOutput) {
  Limits l = default_limits(robot_);
  l.effort_rate_max = 0.01 * effort_max_ / dt_;
  LimitChecker c = make_after_state(l, 1);
  JointVector bad = JointVector::Zero(n_);
  bad[1] = kNaN;
  EXPECT_FALSE(c.set_last_output(bad));
  EXPECT_FALSE(c.set_last_output(JointVector::Zero(n_ - 1)));
  EXPECT_FALSE(c.has_last_output()) << "a rejected set_last_output changes nothing";
  ASSERT_TRUE(c.set_last_output(JointVector::Zero(n_)));  // e.g. the end of a controlled stop
  JointVector tau = JointVector::Zero(n_);
  tau[1] = 0.5 * effort_max_[1];
  JointVector out;
  const CheckResult& r = c.check_effort(1, tau, out);
  ASSERT_EQ(r.count, 1);
  EXPECT_EQ(r.verdicts[0].check, Check::kEffortRate);
  EXPECT_LE(std::abs(out[1]), 0.01 * effort_max_[1] * (1 + 1e-12));
  EXPECT_GT(out[1], 0.0099 * effort_max_[1]);
}

TEST_P(LimitCheckerTest, ResetForgetsSeqsLastOutputAndKinematics) {
  Limits l = default_limits(robot_);
  l.effort_rate_max = 0.01 * effort_max_ / dt_;
  LimitChecker c = make_after_state(l, 100);
  JointVector out;
  ASSERT_FALSE(c.check_effort(100, tau_, out).tripped);
  c.reset();
  EXPECT_FALSE(c.has_last_output());
  EXPECT_FALSE(c.has_kinematics());
  const CheckResult& none = c.check_effort(5, tau_, out);
  ASSERT_TRUE(none.tripped);
  EXPECT_EQ(none.verdicts[0].check, Check::kNoState);
  c.reset();
  EXPECT_FALSE(c.check_state(5, q_, q_dot_, X_).tripped) << "seq 5 < 100 is fine after reset";
  const JointVector tau = 0.5 * effort_max_;  // a jump from tau_: no rate limit on the first one
  const CheckResult& r = c.check_effort(5, tau, out);
  EXPECT_EQ(r.count, 0);
  EXPECT_TRUE(out == tau);
}

TEST_P(LimitCheckerTest, StaleEffortIsRejectedAndChangesNothing) {
  Limits l = default_limits(robot_);
  l.effort_rate_max = 0.01 * effort_max_ / dt_;
  LimitChecker c = make_after_state(l, 10);
  JointVector out;
  ASSERT_FALSE(c.check_effort(10, tau_, out).tripped);
  JointVector garbage = JointVector::Constant(n_, kNaN);
  const CheckResult& r = c.check_effort(9, garbage, out);
  EXPECT_TRUE(r.tripped);
  EXPECT_TRUE(r.rejected);
  EXPECT_TRUE(all_zero(out, n_));
  // Older than the state and than the last effort; dropped unread: nothing about its NaNs.
  ASSERT_EQ(r.count, 2);
  EXPECT_EQ(r.verdicts[0].check, Check::kStaleSeq);
  EXPECT_EQ(r.verdicts[0].input, Input::kSeq);
  EXPECT_EQ(r.verdicts[0].value, 9.0);
  EXPECT_EQ(r.verdicts[0].limit, 10.0);
  EXPECT_EQ(r.verdicts[1].check, Check::kOutOfOrderSeq);
  // The rate reference is still tau_ (not the zeros of the rejected sample): a small change
  // from tau_ passes untouched.
  JointVector tau = tau_;
  tau[0] += 0.005 * effort_max_[0];
  const CheckResult& next = c.check_effort(10, tau, out);
  EXPECT_EQ(next.count, 0);
  EXPECT_TRUE(out == tau);
}

// A realtime supervisor forwards an effort up to a bounded number of cycles late (for its own
// state): within the bound it is checked like a fresh one; beyond it, stale, named with the
// oldest seq that was acceptable.
TEST_P(LimitCheckerTest, ALateEffortWithinItsBoundIsCheckedLikeAFreshOne) {
  LimitChecker c = make_after_state(default_limits(robot_), 10);
  JointVector out;
  const CheckResult& ok = c.check_effort(7, tau_, out, /*late_cycles=*/3);
  EXPECT_FALSE(ok.tripped);
  EXPECT_TRUE(out == tau_);
  const CheckResult& r = c.check_effort(8, tau_, out, /*late_cycles=*/1);
  ASSERT_TRUE(r.tripped);
  EXPECT_TRUE(r.rejected);
  EXPECT_EQ(r.verdicts[0].check, Check::kStaleSeq);
  EXPECT_EQ(r.verdicts[0].value, 8.0);
  EXPECT_EQ(r.verdicts[0].limit, 9.0);
  // Order still holds: nothing older than the last accepted one.
  const CheckResult& back = c.check_effort(6, tau_, out, /*late_cycles=*/5);
  ASSERT_TRUE(back.tripped);
  EXPECT_EQ(back.verdicts[0].check, Check::kOutOfOrderSeq);
}

TEST_P(LimitCheckerTest, OutOfOrderEffortIsRejected) {
  LimitChecker c = make_after_state(default_limits(robot_), 10);
  JointVector out;
  // An effort answering a newer state than the one checked (realtime mode) is accepted.
  ASSERT_FALSE(c.check_effort(12, tau_, out).tripped);
  const CheckResult& r = c.check_effort(11, tau_, out);
  EXPECT_TRUE(r.tripped);
  EXPECT_TRUE(r.rejected);
  EXPECT_TRUE(all_zero(out, n_));
  ASSERT_EQ(r.count, 1);
  EXPECT_EQ(r.verdicts[0].check, Check::kOutOfOrderSeq);
  EXPECT_EQ(r.verdicts[0].value, 11.0);
  EXPECT_EQ(r.verdicts[0].limit, 12.0);
  // Both at once: older than the state and than the last effort.
  const CheckResult& both = c.check_effort(3, tau_, out);
  ASSERT_EQ(both.count, 2);
  EXPECT_EQ(both.verdicts[0].check, Check::kStaleSeq);
  EXPECT_EQ(both.verdicts[1].check, Check::kOutOfOrderSeq);
  EXPECT_TRUE(both.rejected);
}

TEST_P(LimitCheckerTest, RepeatedSeqIsAccepted) {
  LimitChecker c = make_after_state(default_limits(robot_), 10);
  JointVector out;
  EXPECT_FALSE(c.check_effort(10, tau_, out).tripped);
  EXPECT_FALSE(c.check_effort(10, tau_, out).tripped) << "the same state answered again";
  EXPECT_FALSE(c.check_state(10, q_, q_dot_, X_).tripped);
  EXPECT_FALSE(c.check_effort(10, tau_, out).tripped);
}

TEST_P(LimitCheckerTest, OutOfOrderStateIsRejectedAndKeepsTheKinematics) {
  LimitChecker c = make_after_state(default_limits(robot_), 10);
  PoseVector X_nan = X_;
  X_nan[0] = kNaN;
  const CheckResult& s = c.check_state(9, q_, q_dot_, X_nan);
  EXPECT_TRUE(s.tripped);
  EXPECT_TRUE(s.rejected);
  ASSERT_EQ(s.count, 1);
  EXPECT_EQ(s.verdicts[0].check, Check::kOutOfOrderSeq);
  EXPECT_EQ(s.verdicts[0].value, 9.0);
  EXPECT_EQ(s.verdicts[0].limit, 10.0);
  EXPECT_TRUE(c.has_kinematics()) << "the NaN pose of the dropped state was not read";
  JointVector out;
  EXPECT_FALSE(c.check_effort(10, tau_, out).tripped);
}

TEST_P(LimitCheckerTest, NonFiniteEffortTripsNamingTheEntry) {
  LimitChecker c = make_after_state(default_limits(robot_), 1);
  for (const double bad : {kNaN, kInf, -kInf})
    for (int i = 0; i < n_; ++i) {
      JointVector tau = tau_;
      tau[i] = bad;
      JointVector out;
      const CheckResult& r = c.check_effort(1, tau, out);
      ASSERT_TRUE(r.tripped) << bad << " at " << i;
      EXPECT_FALSE(r.rejected);
      EXPECT_TRUE(all_zero(out, n_));
      ASSERT_EQ(r.count, 1);
      EXPECT_EQ(r.verdicts[0].check, Check::kNonFinite);
      EXPECT_EQ(r.verdicts[0].input, Input::kEffort);
      EXPECT_EQ(r.verdicts[0].actuator, i);
      if (std::isnan(bad))
        EXPECT_TRUE(std::isnan(r.verdicts[0].value));
      else
        EXPECT_EQ(r.verdicts[0].value, bad);
    }
}

TEST_P(LimitCheckerTest, WrongSizeInputsTrip) {
  LimitChecker c = make_after_state(default_limits(robot_), 1);
  JointVector out;
  const CheckResult& e = c.check_effort(1, tau_.head(n_ - 1), out);
  EXPECT_TRUE(e.tripped);
  EXPECT_TRUE(all_zero(out, n_)) << "out has one entry per actuator even then";
  ASSERT_EQ(e.count, 1);
  EXPECT_EQ(e.verdicts[0].check, Check::kWrongSize);
  EXPECT_EQ(e.verdicts[0].value, n_ - 1);
  EXPECT_EQ(e.verdicts[0].limit, n_);

  const CheckResult& s = c.check_state(2, q_.head(n_ - 1), q_dot_.head(n_ - 1), X_.head(m_ - 1));
  EXPECT_TRUE(s.tripped);
  ASSERT_EQ(s.count, 3);
  const Input inputs[] = {Input::kJointPosition, Input::kJointVelocity, Input::kPose};
  const int expected[] = {n_, n_, m_};
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(s.verdicts[k].check, Check::kWrongSize) << k;
    EXPECT_EQ(s.verdicts[k].input, inputs[k]);
    EXPECT_EQ(s.verdicts[k].value, expected[k] - 1);
    EXPECT_EQ(s.verdicts[k].limit, expected[k]);
  }
  EXPECT_FALSE(c.has_kinematics());
  EXPECT_EQ(c.check_effort(2, tau_, out).verdicts[0].check, Check::kNoState);
}

TEST_P(LimitCheckerTest, NonFiniteStateTripsNamingTheInput) {
  LimitChecker c = make(default_limits(robot_));
  JointVector q = q_, q_dot = q_dot_;
  PoseVector X = X_;
  q[0] = kNaN;
  q_dot[n_ - 1] = -kInf;
  const CheckResult& s = c.check_state(1, q, q_dot, X);
  ASSERT_EQ(s.count, 2);
  EXPECT_EQ(s.verdicts[0].check, Check::kNonFinite);
  EXPECT_EQ(s.verdicts[0].input, Input::kJointPosition);
  EXPECT_EQ(s.verdicts[0].actuator, 0);
  EXPECT_EQ(s.verdicts[1].input, Input::kJointVelocity);
  EXPECT_EQ(s.verdicts[1].actuator, n_ - 1);
  EXPECT_EQ(s.verdicts[1].value, -kInf);
  EXPECT_TRUE(c.has_kinematics()) << "X was fine: the efforts can still be checked";

  X[m_ - 1] = kInf;
  const CheckResult& p = c.check_state(2, q_, q_dot_, X);
  ASSERT_EQ(p.count, 1);
  EXPECT_EQ(p.verdicts[0].input, Input::kPose);
  EXPECT_EQ(p.verdicts[0].actuator, m_ - 1);
  EXPECT_FALSE(c.has_kinematics());
}

TEST_P(LimitCheckerTest, JointPositionOutsideItsRangeTrips) {
  Limits l = default_limits(robot_);
  l.q_min = q_.array() - 0.1;
  l.q_max = q_.array() + 0.1;
  LimitChecker c = make(l);
  ASSERT_FALSE(c.check_state(1, q_, q_dot_, X_).tripped);
  JointVector q = q_;
  q[0] = l.q_min[0] - 0.01;
  q[1] = l.q_max[1] + 0.02;
  const CheckResult& r = c.check_state(2, q, q_dot_, X_);
  EXPECT_TRUE(r.tripped);
  ASSERT_EQ(r.count, 2);
  EXPECT_EQ(r.verdicts[0].check, Check::kJointPosition);
  EXPECT_EQ(r.verdicts[0].actuator, 0);
  EXPECT_EQ(r.verdicts[0].value, q[0]);
  EXPECT_EQ(r.verdicts[0].limit, l.q_min[0]);
  EXPECT_EQ(r.verdicts[1].actuator, 1);
  EXPECT_EQ(r.verdicts[1].value, q[1]);
  EXPECT_EQ(r.verdicts[1].limit, l.q_max[1]);
  EXPECT_TRUE(r.verdicts[1].tripped);
}

TEST_P(LimitCheckerTest, JointVelocityAboveItsLimitTrips) {
  Limits l = default_limits(robot_);
  l.q_dot_max = JointVector::Constant(n_, 1.0);
  LimitChecker c = make(l);
  JointVector q_dot = JointVector::Zero(n_);
  q_dot[2] = -1.5;
  const CheckResult& r = c.check_state(1, q_, q_dot, X_);
  EXPECT_TRUE(r.tripped);
  ASSERT_EQ(r.count, 1);
  EXPECT_EQ(r.verdicts[0].check, Check::kJointVelocity);
  EXPECT_EQ(r.verdicts[0].actuator, 2);
  EXPECT_EQ(r.verdicts[0].value, -1.5);
  EXPECT_EQ(r.verdicts[0].limit, 1.0);
}

TEST_P(LimitCheckerTest, WorkspaceBoxTripsOnEachAxis) {
  Limits l = default_limits(robot_);
  l.q_min = JointVector::Constant(n_, -kInf);  // leave the joint ranges out of it
  l.q_max = JointVector::Constant(n_, kInf);
  const Eigen::Vector3d P = robot_.platform_position(X_);
  l.workspace.box_min = P.array() - 0.01;
  l.workspace.box_max = P.array() + 0.01;
  LimitChecker c = make(l);
  ASSERT_FALSE(c.check_state(1, q_, q_dot_, X_).tripped);
  int axes_checked = 0;
  for (const robots::Axis axis : {robots::Axis::kX, robots::Axis::kY, robots::Axis::kZ}) {
    const int pose_index = robot_.axis_index(axis);
    if (pose_index < 0) continue;  // Dual-V has no z
    const int a = static_cast<int>(axis);
    for (const double sign : {1.0, -1.0}) {
      PoseVector X = X_;
      X[pose_index] += sign * 0.02;
      const CheckResult& r = c.check_state(2, q_, q_dot_, X);
      const Verdict* v = r.find(Check::kWorkspace);
      ASSERT_NE(v, nullptr) << "axis " << a << " sign " << sign;
      EXPECT_TRUE(r.tripped);
      EXPECT_EQ(v->actuator, a);
      EXPECT_EQ(v->value, X[pose_index]);
      EXPECT_EQ(v->limit, sign > 0 ? l.workspace.box_max[a] : l.workspace.box_min[a]);
      EXPECT_EQ(r.count, 1) << "only that axis, and the pose is reachable";
    }
    ++axes_checked;
  }
  EXPECT_GE(axes_checked, 2);
}

TEST_P(LimitCheckerTest, WorkspaceCylinderTripsOnRadiusAndHeight) {
  Limits l = default_limits(robot_);
  const Eigen::Vector3d P = robot_.platform_position(X_);
  l.workspace.shape = Workspace::Shape::kCylinder;
  l.workspace.cylinder_center_xy = P.head<2>();
  l.workspace.cylinder_radius = 0.01;
  l.workspace.z_min = P.z() - 0.01;
  l.workspace.z_max = P.z() + 0.01;
  LimitChecker c = make(l);
  ASSERT_FALSE(c.check_state(1, q_, q_dot_, X_).tripped);

  PoseVector X = X_;
  X[robot_.axis_index(robots::Axis::kX)] += 0.015;
  const CheckResult& radial = c.check_state(2, q_, q_dot_, X);
  ASSERT_EQ(radial.count, 1);
  EXPECT_EQ(radial.verdicts[0].check, Check::kWorkspace);
  EXPECT_EQ(radial.verdicts[0].actuator, -1);
  EXPECT_NEAR(radial.verdicts[0].value, 0.015, 1e-12);
  EXPECT_EQ(radial.verdicts[0].limit, 0.01);

  l.workspace.z_max = P.z() - 0.001;  // the height bound, on every robot (Dual-V: z = 0)
  l.workspace.z_min = P.z() - 0.002;
  LimitChecker low = make(l);
  const CheckResult& height = low.check_state(1, q_, q_dot_, X_);
  ASSERT_EQ(height.count, 1);
  EXPECT_EQ(height.verdicts[0].actuator, 2);
  EXPECT_EQ(height.verdicts[0].value, P.z());
  EXPECT_EQ(height.verdicts[0].limit, l.workspace.z_max);
}

TEST_P(LimitCheckerTest, UnreachablePoseTripsOnGeometryAndLeavesNoKinematics) {
  Limits l = default_limits(robot_);
  l.workspace.shape = Workspace::Shape::kNone;  // so that geometry is the only verdict
  LimitChecker c = make(l);
  PoseVector X = X_;
  X[0] += 10.0;  // x is the first axis of every robot; 10 m is out of reach
  const CheckResult& s = c.check_state(1, q_, q_dot_, X);
  EXPECT_TRUE(s.tripped);
  ASSERT_EQ(s.count, 1);
  EXPECT_EQ(s.verdicts[0].check, Check::kGeometry);
  EXPECT_EQ(s.geometry, robots::GeometryStatus::kUnreachable);
  JointVector out;
  const CheckResult& e = c.check_effort(1, tau_, out);
  EXPECT_TRUE(e.tripped);
  ASSERT_EQ(e.count, 1);
  EXPECT_EQ(e.verdicts[0].check, Check::kNoState);
  EXPECT_TRUE(all_zero(out, n_));
}

TEST_P(LimitCheckerTest, EffortBeforeAnyStateTrips) {
  LimitChecker c = make(default_limits(robot_));
  JointVector out = JointVector::Constant(n_, 1.0);
  const CheckResult& r = c.check_effort(0, tau_, out);
  EXPECT_TRUE(r.tripped);
  EXPECT_FALSE(r.rejected);
  ASSERT_EQ(r.count, 1);
  EXPECT_EQ(r.verdicts[0].check, Check::kNoState);
  EXPECT_TRUE(all_zero(out, n_));
}

TEST_P(LimitCheckerTest, OutMayBeTheInput) {
  LimitChecker separate = make_after_state(default_limits(robot_), 1);
  LimitChecker aliased = make_after_state(default_limits(robot_), 1);
  JointVector tau = tau_;
  tau[0] = 3.0 * effort_max_[0];
  JointVector out;
  separate.check_effort(1, tau, out);
  const CheckResult& r = aliased.check_effort(1, tau, tau);
  EXPECT_TRUE(r.modified);
  EXPECT_TRUE(tau == out);
}

TEST_P(LimitCheckerTest, RealTimeCallsAllocateNothing) {
  Limits l = default_limits(robot_);
  l.effort_rate_max = 0.01 * effort_max_ / dt_;
  l.q_dot_max = JointVector::Constant(n_, 100.0);
  l.project_internal_forces = true;
  l.internal_force_norm_max = 0.1 * effort_max_.minCoeff();
  l.internal_force_component_max = 0.05 * effort_max_.minCoeff();
  l.internal_force_action = Action::kSaturate;
  LimitChecker c = make(l);
  const JointVector big = 3.0 * effort_max_;
  const JointVector nan = JointVector::Constant(n_, kNaN);
  PoseVector far = X_;
  far[0] += 10.0;
  JointVector out;
  int trips = 0;
  const testing::AllocationScope allocations;
  for (std::uint64_t seq = 1; seq <= 200; ++seq) {
    trips += c.check_state(seq, q_, q_dot_, X_).tripped;
    trips += c.check_effort(seq, tau_, out).tripped;
    trips += c.check_effort(seq, big, out).tripped;
    trips += c.check_effort(seq, nan, out).tripped;
    trips += c.check_effort(seq - 1, tau_, out).tripped;
    trips += c.check_effort_at(X_, seq - 1, big, out, 1).tripped;  // a late one, at its pose
    trips += c.check_effort_at(far, seq, tau_, out).tripped;
    trips += c.check_state(seq, q_, q_dot_, far).tripped;
    trips += c.check_effort(seq, tau_, out).tripped;
    c.set_last_output(tau_);
    if (seq % 50 == 0) c.reset();
  }
  EXPECT_EQ(allocations.allocations(), 0u);
  EXPECT_GT(trips, 0) << "the loop went through the trip paths";
}

TEST_P(LimitCheckerTest, ConstructorNamesTheOffendingField) {
  const Limits good = default_limits(robot_);
  const std::string n = std::to_string(n_);
  std::vector<std::pair<Limits, std::string>> cases;
  auto add = [&](auto mutate, std::string expected) {
    Limits l = good;
    mutate(l);
    cases.emplace_back(std::move(l), std::move(expected));
  };
  add([](Limits& l) { l.effort_max[2] = -1; },
      "limits.effort_max[2] = -1: expected a finite value > 0");
  add([](Limits& l) { l.effort_max[0] = kInf; },
      "limits.effort_max[0] = inf: expected a finite value > 0");
  add([&](Limits& l) { l.effort_max = JointVector::Ones(n_ - 1); },
      "limits.effort_max has " + std::to_string(n_ - 1) + " entries: expected " + n +
          " (one per actuator of " + robot_.name() + ")");
  add([](Limits& l) { l.effort_rate_max[0] = 0; },
      "limits.effort_rate_max[0] = 0: expected > 0 (+inf for no limit)");
  add([](Limits& l) { l.q_min[1] = 2, l.q_max[1] = 1; },
      "limits.q_min[1] = 2: expected <= limits.q_max[1] = 1");
  add([](Limits& l) { l.q_max[0] = kNaN; },
      "limits.q_max[0] = nan: expected a number (+inf for no limit)");
  add([](Limits& l) { l.q_dot_max[0] = -1; },
      "limits.q_dot_max[0] = -1: expected > 0 (+inf for no limit)");
  add([&](Limits& l) { l.q_dot_max = JointVector(); }, "limits.q_dot_max has 0 entries: expected " +
                                                           n + " (one per actuator of " +
                                                           robot_.name() + ")");
  add([](Limits& l) { l.workspace.box_min[2] = 1, l.workspace.box_max[2] = 0.5; },
      "limits.workspace.box_min[2] = 1: expected <= limits.workspace.box_max[2] = 0.5");
  add(
      [](Limits& l) {
        l.workspace.shape = Workspace::Shape::kCylinder;
        l.workspace.cylinder_radius = -0.1;
      },
      "limits.workspace.cylinder_radius = -0.1: expected > 0 (+inf for no limit)");
  add(
      [](Limits& l) {
        l.workspace.shape = Workspace::Shape::kCylinder;
        l.workspace.z_min = 0.3, l.workspace.z_max = -0.3;
      },
      "limits.workspace.z_min = 0.3: expected <= limits.workspace.z_max = -0.3");
  add([](Limits& l) { l.internal_force_norm_max = 0; },
      "limits.internal_force_norm_max = 0: expected > 0 (+inf for no limit)");
  add([](Limits& l) { l.internal_force_component_max = kNaN; },
      "limits.internal_force_component_max = nan: expected > 0 (+inf for no limit)");
  for (const auto& [limits, expected] : cases) EXPECT_EQ(construction_error(limits, dt_), expected);
  EXPECT_EQ(construction_error(good, 0.0), "dt = 0: expected a finite control period > 0 (s)");
  EXPECT_EQ(construction_error(good, dt_), "(no error)");
}

INSTANTIATE_TEST_SUITE_P(limits, LimitCheckerTest, ::testing::ValuesIn(robots::robot_names()),
                         [](const auto& test) { return std::string(test.param); });

// --- redundant robots: internal forces [4.47–4.48] -----------------------------------------

class InternalForceTest : public LimitCheckerTest {
 protected:
  /// A unit vector in the null space of Jmᵀ: (I − R)w for a fixed w, normalised.
  JointVector internal_direction() const {
    JointVector w(n_);
    for (int i = 0; i < n_; ++i) w[i] = (i % 2 == 0 ? 1.0 : -1.0) * (1.0 + i);
    const JointVector v = internal_projector_ * w;
    return v / v.norm();
  }
  double bound() const { return 0.05 * effort_max_.minCoeff(); }
};

TEST_P(InternalForceTest, SpikeInTheNullSpaceTripsWithItsNorm) {
  const JointVector v = internal_direction();
  ASSERT_LT((k_.Jm.transpose() * v).norm(), 1e-9) << "no platform wrench: Jmᵀ v = 0";
  Limits l = default_limits(robot_);
  l.internal_force_norm_max = bound();
  LimitChecker c = make_after_state(l, 1);
  JointVector out;
  ASSERT_EQ(c.check_effort(1, tau_, out).count, 0) << "the model's effort has no internal part";
  const JointVector tau = tau_ + 2.0 * bound() * v;
  const CheckResult& r = c.check_effort(1, tau, out);
  EXPECT_TRUE(r.tripped);
  EXPECT_TRUE(all_zero(out, n_));
  ASSERT_EQ(r.count, 1);
  EXPECT_EQ(r.verdicts[0].check, Check::kInternalForce);
  EXPECT_EQ(r.verdicts[0].actuator, -1);
  EXPECT_NEAR(r.verdicts[0].value, 2.0 * bound(), 1e-9 * bound());
  EXPECT_EQ(r.verdicts[0].limit, bound());
  EXPECT_NEAR(r.internal_force_in, 2.0 * bound(), 1e-9 * bound());
}

TEST_P(InternalForceTest, ComponentBoundTripsOnEachComponentAboveIt) {
  const JointVector v = internal_direction();
  const double largest = v.cwiseAbs().maxCoeff();
  Limits l = default_limits(robot_);
  l.internal_force_component_max = bound();
  LimitChecker c = make_after_state(l, 1);
  const JointVector spike = 1.5 * bound() / largest * v;  // largest entry 1.5 × the bound
  JointVector out;
  const CheckResult& r = c.check_effort(1, tau_ + spike, out);
  EXPECT_TRUE(r.tripped);
  EXPECT_TRUE(all_zero(out, n_));
  int expected = 0;
  for (int i = 0; i < n_; ++i) {
    // Well clear of the bound, so that rounding cannot decide.
    ASSERT_GT(std::abs(std::abs(spike[i]) - bound()), 1e-6 * bound()) << i;
    if (std::abs(spike[i]) < bound()) continue;
    ASSERT_LT(expected, r.count);
    const Verdict& verdict = r.verdicts[expected++];
    EXPECT_EQ(verdict.check, Check::kInternalForceComponent);
    EXPECT_EQ(verdict.actuator, i);
    EXPECT_NEAR(verdict.value, spike[i], 1e-9 * bound());
    EXPECT_EQ(verdict.limit, bound());
    EXPECT_TRUE(verdict.tripped);
  }
  EXPECT_GE(expected, 1);
  EXPECT_EQ(r.count, expected) << "one verdict per component above the bound, and the norm "
                                  "bound is off";
}

TEST_P(InternalForceTest, ProjectionRemovesTheSpike) {
  Limits l = default_limits(robot_);
  l.internal_force_norm_max = bound();
  l.project_internal_forces = true;
  LimitChecker c = make_after_state(l, 1);
  const JointVector tau = tau_ + 2.0 * bound() * internal_direction();
  JointVector out;
  const CheckResult& r = c.check_effort(1, tau, out);
  EXPECT_FALSE(r.tripped);
  EXPECT_EQ(r.count, 0);
  EXPECT_TRUE(r.modified);
  EXPECT_NEAR(r.internal_force_in, 2.0 * bound(), 1e-9 * bound());
  EXPECT_LT(r.internal_force_out, 1e-9 * bound());
  EXPECT_LT((out - tau_).norm(), 1e-9 * tau_.norm()) << "Γ* = RΓ [4.48] gives back the model's";
}

TEST_P(InternalForceTest, SaturateScalesTheInternalForceDownToTheBound) {
  Limits l = default_limits(robot_);
  l.internal_force_norm_max = bound();
  l.internal_force_action = Action::kSaturate;
  LimitChecker c = make_after_state(l, 1);
  const JointVector tau = tau_ + 3.0 * bound() * internal_direction();
  JointVector out;
  const CheckResult& r = c.check_effort(1, tau, out);
  EXPECT_FALSE(r.tripped);
  ASSERT_EQ(r.count, 1);
  EXPECT_EQ(r.verdicts[0].check, Check::kInternalForce);
  EXPECT_FALSE(r.verdicts[0].tripped);
  EXPECT_NEAR(r.verdicts[0].value, 3.0 * bound(), 1e-9 * bound());
  const double internal_out = (internal_projector_ * out).norm();
  EXPECT_LE(internal_out, bound());
  EXPECT_GT(internal_out, (1.0 - 1e-6) * bound()) << "scaled to the bound, not removed";
  EXPECT_LT((k_.Jm.transpose() * (out - tau)).norm(), 1e-9 * tau.norm())
      << "the platform wrench Jmᵀ Γ is unchanged";
}

TEST_P(InternalForceTest, ClampingThatCreatesInternalForceTrips) {
  // An effort with no internal part whose actuator 0 is at twice its limit: clamping it adds
  // −(Γ_0 − Γmax_0) e_0, whose internal part is that times ‖(I − R) e_0‖.
  const JointVector e0 = R_.col(0);  // R e_0: in the range of Jm
  ASSERT_GT(e0[0], 1e-3);
  JointVector tau = tau_ + (2.0 * effort_max_[0] - tau_[0]) / e0[0] * e0;
  ASSERT_NEAR(tau[0], 2.0 * effort_max_[0], 1e-9 * effort_max_[0]);
  ASSERT_LT((internal_projector_ * tau).norm(), 1e-9 * tau.norm());
  const double leak = internal_projector_.col(0).norm();
  ASSERT_GT(leak, 1e-3) << "actuator 0 alone must not span the range of Jm";

  Limits loose = default_limits(robot_);
  loose.internal_force_norm_max = 1e3 * effort_max_.maxCoeff();
  LimitChecker ok = make_after_state(loose, 1);
  JointVector out;
  const CheckResult& passed = ok.check_effort(1, tau, out);
  EXPECT_FALSE(passed.tripped);
  EXPECT_EQ(out[0], effort_max_[0]);
  EXPECT_GT(passed.internal_force_out, 0.5 * leak * effort_max_[0]);

  Limits tight = loose;
  tight.internal_force_norm_max = 0.1 * leak * effort_max_[0];
  LimitChecker c = make_after_state(tight, 1);
  const CheckResult& r = c.check_effort(1, tau, out);
  EXPECT_TRUE(r.tripped);
  EXPECT_TRUE(all_zero(out, n_));
  const Verdict* clamp = r.find(Check::kEffortLimit);
  ASSERT_NE(clamp, nullptr);
  EXPECT_FALSE(clamp->tripped) << "the clamp itself was fine";
  ASSERT_GE(r.first_trip, 0);
  const Verdict& trip = r.verdicts[r.first_trip];
  EXPECT_EQ(trip.check, Check::kInternalForce);
  EXPECT_EQ(trip.input, Input::kEffort);
  EXPECT_GT(trip.value, tight.internal_force_norm_max);
}

// A late effort (it answers state 1, the last checked state is 2, at another pose) is judged by
// check_effort_at at its own state's pose: R moves with the pose [4.47]. The last state's
// kinematics stay for the next check_effort; no kinematics at the given pose is a trip.
TEST_P(InternalForceTest, ALateEffortIsJudgedAtThePoseOfItsOwnState) {
  Limits l = default_limits(robot_);
  l.internal_force_norm_max = bound();
  l.internal_force_action = Action::kSaturate;
  LimitChecker c = make_after_state(l, 1);
  const PoseVector Y = robot_.pose_from_offset(0.3 * robot_.description().workspace_min);
  ASSERT_FALSE(c.check_state(2, robot_.inverse_geometry(Y), JointVector::Zero(n_), Y).tripped);
  const JointMatrix a_newest = c.internal_force_projector();
  ASSERT_GT((a_newest - internal_projector_).norm(), 1e-3) << "R differs between the poses";
  const JointVector tau = tau_ + 3.0 * bound() * internal_direction();  // internal at X_
  JointVector out;
  const CheckResult& r = c.check_effort_at(X_, 1, tau, out, 1);
  EXPECT_FALSE(r.tripped);
  ASSERT_GE(r.count, 1);
  EXPECT_EQ(r.verdicts[0].check, Check::kInternalForce);
  EXPECT_NEAR(r.internal_force_in, 3.0 * bound(), 1e-9 * bound());
  EXPECT_LE((internal_projector_ * out).norm(), bound()) << "bounded where it answers";
  EXPECT_LT((c.effort_internal_force_projector() - internal_projector_).norm(), 1e-9);
  EXPECT_EQ(c.internal_force_projector(), a_newest) << "the last state's kinematics stay";

  c.check_effort(2, tau_, out);
  EXPECT_EQ(c.effort_internal_force_projector(), a_newest);

  PoseVector nowhere = X_;
  nowhere[0] = kNaN;
  const CheckResult& lost = c.check_effort_at(nowhere, 2, tau_, out, 1);
  EXPECT_TRUE(lost.tripped);
  EXPECT_FALSE(lost.rejected);
  EXPECT_TRUE(all_zero(out, n_));
  ASSERT_GE(lost.first_trip, 0);
  EXPECT_EQ(lost.verdicts[lost.first_trip].check, Check::kGeometry);
  EXPECT_EQ(lost.verdicts[lost.first_trip].input, Input::kPose);
  // Too late for its bound: rejected on its seq first, whatever its pose.
  const CheckResult& stale = c.check_effort_at(nowhere, 0, tau_, out, 1);
  EXPECT_TRUE(stale.rejected);
  EXPECT_EQ(stale.find(Check::kGeometry), nullptr);
}

INSTANTIATE_TEST_SUITE_P(limits, InternalForceTest, ::testing::Values("dual_v", "arrow"),
                         [](const auto& test) { return std::string(test.param); });

// --- non-redundant robots: R = I ------------------------------------------------------------

class NonRedundantTest : public LimitCheckerTest {};

TEST_P(NonRedundantTest, InternalForceBoundsAreInert) {
  Limits l = default_limits(robot_);
  l.internal_force_norm_max = 1e-300;  // R = I [4.47]: no effort has an internal part
  l.internal_force_component_max = 1e-300;
  l.project_internal_forces = true;
  LimitChecker c = make_after_state(l, 1);
  JointVector out;
  const CheckResult& r = c.check_effort(1, 0.9 * effort_max_, out);
  EXPECT_EQ(r.count, 0);
  EXPECT_EQ(r.internal_force_in, 0.0);
  EXPECT_TRUE(out == 0.9 * effort_max_);
}

INSTANTIATE_TEST_SUITE_P(limits, NonRedundantTest, ::testing::Values("delta", "veloce"),
                         [](const auto& test) { return std::string(test.param); });

// --- names and the fixed-capacity result -----------------------------------------------------

class CheckNameTest : public ::testing::TestWithParam<std::pair<Check, std::string_view>> {};

TEST_P(CheckNameTest, IsShortSnakeCase) {
  EXPECT_EQ(to_string(GetParam().first), GetParam().second);
}

INSTANTIATE_TEST_SUITE_P(
    limits, CheckNameTest,
    ::testing::Values(
        std::pair{Check::kNone, "none"}, std::pair{Check::kWrongSize, "wrong_size"},
        std::pair{Check::kNonFinite, "non_finite"}, std::pair{Check::kStaleSeq, "stale_seq"},
        std::pair{Check::kOutOfOrderSeq, "out_of_order_seq"},
        std::pair{Check::kEffortLimit, "effort_limit"},
        std::pair{Check::kEffortRate, "effort_rate"},
        std::pair{Check::kJointPosition, "joint_position"},
        std::pair{Check::kJointVelocity, "joint_velocity"},
        std::pair{Check::kWorkspace, "workspace"},
        std::pair{Check::kInternalForce, "internal_force"},
        std::pair{Check::kInternalForceComponent, "internal_force_component"},
        std::pair{Check::kGeometry, "geometry"}, std::pair{Check::kNoState, "no_state"},
        std::pair{Check::kWrongRobot, "wrong_robot"}, std::pair{Check::kFutureSeq, "future_seq"},
        std::pair{Check::kSustainedSaturation, "sustained_saturation"}),
    [](const auto& test) { return std::string(test.param.second); });

// Every check counted by kCheckCount has its own name (the tables indexed by check cover them
// all, whatever order checks are added in).
TEST(CheckNames, EveryCheckBelowTheCountHasItsOwnName) {
  std::set<std::string_view> names;
  for (int c = 0; c < kCheckCount; ++c) {
    const auto name = to_string(static_cast<Check>(c));
    EXPECT_NE(name, "unknown") << c;
    EXPECT_TRUE(names.insert(name).second) << name << " twice";
  }
  EXPECT_EQ(to_string(Check::kCount), "unknown");
  EXPECT_EQ(kCheckCount, static_cast<int>(Check::kSustainedSaturation) + 1);
}

/// Parameter: how many non-tripping verdicts arrive before three tripping ones.
class CheckResultOverflowTest : public ::testing::TestWithParam<int> {};

TEST_P(CheckResultOverflowTest, KeepsTheTrippingVerdicts) {
  const int notes = GetParam();
  CheckResult r;
  for (int k = 0; k < notes; ++k)
    r.add({Check::kEffortLimit, k % 6, 2.0 + k, 1.0, false, Input::kEffort});
  EXPECT_FALSE(r.tripped);
  const Check trips[] = {Check::kInternalForce, Check::kEffortRate, Check::kGeometry};
  for (const Check t : trips) r.add({t, -1, 10.0, 1.0, true, Input::kEffort});
  const int total = notes + 3;
  EXPECT_TRUE(r.tripped);
  EXPECT_EQ(r.count, std::min(total, kMaxVerdicts));
  EXPECT_EQ(r.overflow, total - r.count);
  const int kept_notes = std::min(notes, kMaxVerdicts - 3);
  ASSERT_EQ(r.first_trip, kept_notes);
  for (int k = 0; k < kept_notes; ++k) EXPECT_EQ(r.verdicts[k].value, 2.0 + k) << "in order";
  for (int k = 0; k < 3; ++k) EXPECT_EQ(r.verdicts[kept_notes + k].check, trips[k]);

  r.clear();
  for (int k = 0; k < kMaxVerdicts + notes; ++k)
    r.add({Check::kJointPosition, k, 1.0 * k, 0.0, true, Input::kJointPosition});
  EXPECT_EQ(r.count, kMaxVerdicts);
  EXPECT_EQ(r.overflow, notes);
  EXPECT_EQ(r.verdicts[kMaxVerdicts - 1].value, kMaxVerdicts - 1) << "full of trips: first kept";
}

INSTANTIATE_TEST_SUITE_P(limits, CheckResultOverflowTest, ::testing::Values(0, 5, 13, 14, 16, 40));

}  // namespace
}  // namespace pkm::supervisor
