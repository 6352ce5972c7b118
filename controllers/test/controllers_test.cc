// Unit tests of the laws' contracts (the closed-loop behaviour is tested in sim/test).
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "law_fixture.h"
#include "pkm/controllers/parameter_estimate.h"
#include "pkm/controllers/registry.h"
#include "pkm/controllers/starting_gains.h"
#include "pkm/robots/catalogue.h"
#include "pkm/testing/allocation_counter.h"
#include "pkm/trajectory/builtin.h"

namespace pkm::controllers {
namespace {

ParameterSet generic_gains(std::string_view law) {
  if (law.rfind("l1", 0) == 0)
    return {{"lambda", {50.0}},    {"am", {-10.0}},       {"z", {100.0}},
            {"xi", {1e4}},         {"theta_max", {50.0}}, {"sigma_max", {30.0}},
            {"filter_wn", {12.0}}, {"filter_zeta", {0.9}}};
  if (law == "nonlinear_gain_dcal")
    return {{"lambda", {10.0}}, {"kp", {50.0}},      {"kv", {2.0}},      {"alpha_p", {1.2}},
            {"alpha_v", {1.1}}, {"delta_p", {1e-3}}, {"delta_v", {1e-2}}};
  if (law == "dcal") return {{"lambda", {10.0}}, {"kp", {50.0}}, {"kv", {2.0}}};
  if (law.find("rise") != std::string_view::npos)
    return {{"alpha1", {40.0}}, {"ks", {2.0}}, {"alpha2", {10.0}}, {"beta", {0.1}}};
  return {{"kp", {50.0}}, {"kd", {2.0}}};
}

using Fixture = LawFixture;

TEST(Laws, EveryLawStepsWithoutAllocatingAndRejectsNaN) {
  for (const char* robot : {"delta", "arrow"}) {
    Fixture f(robot);
    for (auto law : law_names()) {
      auto c = make_controller(law, f.robot, generic_gains(law));
      JointVector effort;
      const testing::AllocationScope allocations;
      for (int i = 0; i < 200; ++i)
        ASSERT_EQ(c->step(f.input(i * 1e-3), 1e-3, effort), StepResult::kOk) << law;
      EXPECT_EQ(allocations.allocations(), 0u) << law << " on " << robot;
      EXPECT_TRUE(effort.allFinite()) << law;
      JointVector bad = f.q;
      bad[0] = std::nan("");
      ControlInput in = f.input(1.0);
      in.q = &bad;
      EXPECT_EQ(c->step(in, 1e-3, effort), StepResult::kInvalidInput) << law;
      EXPECT_EQ(effort.norm(), 0.0) << law;
    }
  }
}

TEST(Laws, HandOverIsBumpless) {
  Fixture f("arrow");
  for (auto law : law_names()) {
    auto c = make_controller(law, f.robot, generic_gains(law));
    JointVector effort, applied = JointVector::LinSpaced(6, -100.0, 150.0);
    c->hand_over(applied);
    ASSERT_EQ(c->step(f.input(0.0), 2e-4, effort), StepResult::kOk);
    EXPECT_LE((effort - applied).norm(), 1e-9) << law;  // the first effort is the applied one
    JointVector next;
    ASSERT_EQ(c->step(f.input(2e-4), 2e-4, next), StepResult::kOk);
    EXPECT_LE((next - effort).norm(), 0.05 * applied.norm() + 1.0) << law;  // no jump after it
  }
}

TEST(Laws, ProjectedEffortsHaveNoInternalForce) {
  Fixture f("arrow");
  JointMatrix R;
  f.robot.internal_force_projector(f.measured, R);
  for (auto law : law_names()) {
    auto c = make_controller(law, f.robot, generic_gains(law));
    JointVector effort;
    ASSERT_EQ(c->step(f.input(0.0), 2e-4, effort), StepResult::kOk);
    EXPECT_LE((effort - R * effort).norm(), 1e-9 * std::max(1.0, effort.norm())) << law;
  }
}

TEST(ParameterEstimate, ProjectionKeepsEstimatesInsideBounds) {
  const auto robot = robots::make_robot("dual_v");
  const ParameterSet set{{"adaptation_gain", {100.0}}, {"estimate_bound", {2.0, 0.1}}};
  const ParameterReader reader("test", set);
  ParameterEstimate est(robot, reader);
  ParameterVector psi = ParameterVector::Constant(3, 1e3);
  for (int i = 0; i < 1000; ++i) est.update(psi, 1e-3);
  EXPECT_DOUBLE_EQ(est.value()[0], 2.0);
  EXPECT_DOUBLE_EQ(est.value()[1], 0.1);
  EXPECT_DOUBLE_EQ(est.value()[2], robot.nominal_parameters()[2]);  // not adapted: nominal
  for (int i = 0; i < 1000; ++i) est.update(-psi, 1e-3);
  EXPECT_DOUBLE_EQ(est.value()[0], -2.0);
}

}  // namespace
}  // namespace pkm::controllers

namespace pkm::controllers {
namespace {

// The gains a law hands to the drives are its own PD part: Γ's sensitivity to −q and −q̇, by
// finite differences, on laws whose other terms do not depend on the measured state (the
// model-based baselines' M(q), G(q) and Han's nonlinear gains do: for them, the gains are only
// checked to be sane).
TEST(Laws, TheGainsHandedToTheDrivesAreTheLawsOwnPdPart) {
  Fixture f("delta");
  const int n = f.robot.num_actuators();
  for (auto law : law_names()) {
    const bool exact = law == "pd" || law == "pd_feedforward" || law == "dcal" ||
                       law.find("rise") != std::string_view::npos || law.rfind("l1", 0) == 0;
    auto base = make_controller(law, f.robot, generic_gains(law));
    JointVector effort, perturbed;
    ASSERT_EQ(base->step(f.input(0.0), 1e-3, effort), StepResult::kOk);  // RISE starts at zero
    const JointVector kp = base->drive_stiffness(), kd = base->drive_damping();
    ASSERT_EQ(kp.size(), n);
    EXPECT_TRUE((kp.array() >= 0).all() && (kd.array() >= 0).all() && kp.allFinite() &&
                kd.allFinite())
        << law;
    EXPECT_GT(kp.norm() + kd.norm(), 0.0) << law << " hands no PD part to the drives";
    if (!exact) continue;
    for (int i = 0; i < n; ++i)
      for (const bool rate : {false, true}) {
        auto a = make_controller(law, f.robot, generic_gains(law));
        auto b = make_controller(law, f.robot, generic_gains(law));
        ASSERT_EQ(a->step(f.input(0.0), 1e-3, effort), StepResult::kOk);
        ASSERT_EQ(b->step(f.input(0.0), 1e-3, effort), StepResult::kOk);
        ASSERT_EQ(a->step(f.input(1e-3), 1e-3, effort), StepResult::kOk);
        const double h = rate ? 1e-4 : 1e-7;
        JointVector q = f.q, q_dot = f.q_dot;
        (rate ? q_dot : q)[i] += h;
        ControlInput in = f.input(1e-3);
        in.q = &q;
        in.q_dot = &q_dot;
        ASSERT_EQ(b->step(in, 1e-3, perturbed), StepResult::kOk);
        const double slope = -(perturbed[i] - effort[i]) / h;
        const double gain = rate ? a->drive_damping()[i] : a->drive_stiffness()[i];
        EXPECT_NEAR(slope, gain, 1e-4 * (1 + gain)) << law << (rate ? " Kd" : " Kp") << i;
      }
  }
}

// Conditional integration: a sample whose previous effort was not applied as computed (held,
// clipped) leaves the integrators and the adaptation where they were; applied, they move.
TEST(Laws, WhatWasNotAppliedIsNotLearntFrom) {
  Fixture f("delta");
  const auto estimates = [](const Controller& c) {
    std::vector<double> v;
    for (const auto& d : c.diagnostics())
      if (d.name.find("hat") != std::string::npos) v.push_back(d.value);
    return v;
  };
  int laws = 0;
  for (auto law : law_names()) {
    const bool integrates =
        law.find("rise") != std::string_view::npos || law.find("dcal") != std::string_view::npos;
    auto frozen = make_controller(law, f.robot, generic_gains(law));
    auto learning = make_controller(law, f.robot, generic_gains(law));
    auto once = make_controller(law, f.robot, generic_gains(law));
    JointVector effort, frozen_effort, learning_effort, once_effort;
    for (auto* c : {frozen.get(), learning.get(), once.get()})
      ASSERT_EQ(c->step(f.input(0.0), 1e-3, effort), StepResult::kOk);
    const auto at_start = estimates(*frozen);
    for (int k = 1; k <= 200; ++k) {
      ControlInput held = f.input(k * 1e-3);
      held.applied_as_computed = false;
      ASSERT_EQ(frozen->step(held, 1e-3, frozen_effort), StepResult::kOk);
      ASSERT_EQ(learning->step(f.input(k * 1e-3), 1e-3, learning_effort), StepResult::kOk);
    }
    ASSERT_EQ(once->step(f.input(0.2), 1e-3, once_effort), StepResult::kOk);
    EXPECT_EQ(estimates(*frozen), at_start) << law;
    if (!at_start.empty()) {
      EXPECT_NE(estimates(*learning), at_start) << law;
    }
    if (integrates) {  // nothing but the integrators and the estimates carries state
      ++laws;
      EXPECT_LE((frozen_effort - once_effort).norm(), 1e-12 * (1 + once_effort.norm())) << law;
      EXPECT_GT((learning_effort - once_effort).norm(), 1e-6) << law << ": nothing integrated";
    }
  }
  EXPECT_EQ(laws, 5);  // RISE, RISE + nominal ff, adaptive RISE, DCAL, nonlinear-gain DCAL
}

}  // namespace
}  // namespace pkm::controllers

namespace pkm::controllers {
namespace {

double gain(const ParameterSet& p, const std::string& name) {
  for (const auto& [n, v] : p.values())
    if (n == name) return v.at(0);
  ADD_FAILURE() << "no " << name;
  return 0;
}

// Issue 29: a robot's starting gains come from its own description — its tuning, or, when it
// states none, its own mass matrix at home — never from another robot's numbers.
TEST(StartingGains, ComeFromTheRobotsOwnTuningOrItsMassMatrix) {
  const double w = 2 * M_PI * 15.0;
  const auto thesis = robots::make_robot("delta");  // tuning: reference inertia 0.02 kg·m²
  EXPECT_DOUBLE_EQ(gain(starting_gains(thesis, "pd"), "kp"), 0.02 * w * w);
  auto own = robots::robot_description("delta");
  own.tuning = {};
  const robots::ParallelRobot plain(own);
  const auto k = plain.kinematics_from_pose(plain.home_pose(), PoseVector::Zero(3));
  JointMatrix M, C;
  JointVector G;
  plain.joint_space_model(k, plain.nominal_parameters(), M, C, G);
  EXPECT_DOUBLE_EQ(gain(starting_gains(plain, "pd"), "kp"), M.diagonal().maxCoeff() * w * w);
  // Twice the masses: twice the gains; and the L1 law's PD part follows the same inertia.
  own.nominal_parameters *= 2.0;
  const robots::ParallelRobot heavy(own);
  EXPECT_NEAR(gain(starting_gains(heavy, "pd"), "kp"), 2 * M.diagonal().maxCoeff() * w * w, 1e-9);
  EXPECT_NEAR(gain(starting_gains(heavy, "l1"), "am"), -2 * 2 * 0.9 * w * M.diagonal().maxCoeff(),
              1e-9);
  // A law from the robot's own gains runs (the registry checks every parameter).
  EXPECT_NO_THROW(
      (void)make_controller("adaptive_rise", heavy, starting_gains(heavy, "adaptive_rise")));
}

}  // namespace
}  // namespace pkm::controllers
