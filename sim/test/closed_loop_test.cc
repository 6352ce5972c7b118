// Every law keeps every robot stable on its thesis trajectory, closed loop against the simulated
// plant with realism the controllers' model lacks (link inertia, friction, plate-mass error).
#include <cstdio>

#include <gtest/gtest.h>

#include "pkm/controllers/registry.h"
#include "pkm/controllers/starting_gains.h"
#include "pkm/robots/catalogue.h"
#include "pkm/sim/closed_loop.h"
#include "pkm/trajectory/builtin.h"
#include "pkm/trajectory/repeated.h"

#include <cmath>

namespace pkm::sim {
namespace {

using controllers::ParameterSet;

struct Case {
  std::string robot, law;
};
void PrintTo(const Case& c, std::ostream* os) {
  *os << c.robot << " " << c.law;
}

class LawsKeepEveryRobotStable : public ::testing::TestWithParam<Case> {};

TEST_P(LawsKeepEveryRobotStable, OnItsThesisTrajectory) {
  const auto& c = GetParam();
  const auto model = robots::make_robot(c.robot);
  ParameterVector truth = model.nominal_parameters();
  truth[model.description().platform_mass_parameter] *= 1.2;  // the model underestimates the plate
  robots::PlantRealism realism;
  realism.link_inertia = true;
  realism.viscous_friction =
      JointVector::Constant(model.num_actuators(), c.robot == "arrow" ? 20.0 : 0.02);
  robots::PlantDynamics plant(model, truth, realism);
  auto controller =
      controllers::make_controller(c.law, model, controllers::starting_gains(model, c.law));
  auto traj = trajectory::make_builtin(references::thesis_trajectory_for(c.robot));
  ClosedLoop loop(std::move(plant), std::move(controller), std::move(traj),
                  model.description().control_rate_hz);
  const RunResult r = loop.run();
  std::printf(
      "[figure] %s %s: RMSE_T %.3f mm, RMSE_R %.3f deg, RMSE_J %.4f, saturated %.2f %%, "
      "max |Γ| %.2f\n",
      c.robot.c_str(), c.law.c_str(), r.rmse_translation_mm, r.rmse_rotation_deg, r.rmse_joint,
      100 * r.saturated_fraction, r.max_abs_effort.maxCoeff());
  ASSERT_FALSE(r.plant_fault) << r.fault;
  EXPECT_LT(r.saturated_fraction, 0.01);
  EXPECT_LT(r.rmse_translation_mm, 5.0);  // bounded: well below the motion amplitude (≥ 50 mm)
  EXPECT_LT(r.rmse_rotation_deg, 2.0);
}

std::vector<Case> all_cases() {
  std::vector<Case> cases;
  for (auto robot : robots::robot_names())
    for (auto law : {"pd", "pd_gravity", "pd_feedforward", "augmented_pd", "computed_torque",
                     "dcal", "nonlinear_gain_dcal", "rise", "rise_nominal_ff", "adaptive_rise",
                     "l1", "l1_nominal_ff", "l1_adaptive_ff"})
      cases.push_back({std::string(robot), law});
  return cases;
}

INSTANTIATE_TEST_SUITE_P(AllRobotsAllLaws, LawsKeepEveryRobotStable,
                         ::testing::ValuesIn(all_cases()), [](const auto& info_) {
                           return info_.param.robot + "_" + info_.param.law;
                         });

// On the exact plant the only error left is the zero-order hold of Γ over a sample, O(dt):
// ten times the rate must give about a tenth of the error.
TEST(ComputedTorque, ExactPlantTracksToNumericalPrecision) {
  auto run = [](double rate_hz) {
    const auto model = robots::make_robot("delta");
    robots::PlantDynamics plant(model, model.nominal_parameters(), robots::PlantRealism{});
    auto controller =
        controllers::make_controller("computed_torque", model, {{"kp", {400.0}}, {"kd", {40.0}}});
    SensorActuatorRealism ideal;
    ideal.saturate = false;
    ClosedLoop loop(std::move(plant), std::move(controller),
                    trajectory::make_builtin("delta_pick_and_place"), rate_hz, ideal);
    return loop.run().rmse_translation_mm;
  };
  const double at_1k = run(1000.0), at_10k = run(10000.0);
  std::printf(
      "[figure] computed torque, exact Delta plant: RMSE_T %.3e mm at 1 kHz, %.3e mm at "
      "10 kHz\n",
      at_1k, at_10k);
  EXPECT_LT(at_10k, at_1k / 7.0);  // first order in dt
  EXPECT_LT(at_10k, 0.02);
}

TEST(Rise, StartsFromZeroEffort) {
  const auto model = robots::make_robot("delta");
  auto rise =
      controllers::make_controller("rise", model, controllers::starting_gains(model, "rise"));
  references::JointReference ref;
  robots::Kinematics kd, km;
  (void)references::joint_reference(
      model, trajectory::make_builtin("delta_pick_and_place")->sample(0.3), ref, kd);
  JointVector q = ref.q + JointVector::Constant(3, 0.01), q_dot = JointVector::Zero(3);
  ASSERT_EQ(model.try_kinematics_from_joints(q, q_dot, ref.X, km), robots::GeometryStatus::kOk);
  JointVector effort;
  ASSERT_EQ(rise->step({0.0, &q, &q_dot, &km, &ref, &kd}, 1e-3, effort),
            controllers::StepResult::kOk);
  EXPECT_LT(effort.norm(), 1e-12);  // Γ(t0) = 0 despite a 10 mrad error
  ASSERT_EQ(rise->step({1e-3, &q, &q_dot, &km, &ref, &kd}, 1e-3, effort),
            controllers::StepResult::kOk);
  EXPECT_GT(effort.norm(), 0.0);  // …and the integral acts from the next sample
}

TEST(Registry, UnknownLawAndParameterAreReported) {
  const auto model = robots::make_robot("delta");
  try {
    (void)controllers::make_controller("pid", model, {});
    FAIL();
  } catch (const controllers::ParameterError& e) {
    EXPECT_NE(std::string(e.what()).find("dcal"), std::string::npos) << e.what();
  }
  try {
    (void)controllers::make_controller("pd", model, {{"kp", {1.0}}, {"kd", {1.0}}, {"kpp", {2.0}}});
    FAIL();
  } catch (const controllers::ParameterError& e) {
    EXPECT_NE(std::string(e.what()).find("kpp"), std::string::npos) << e.what();
  }
  try {
    (void)controllers::make_controller("pd", model, {{"kp", {1.0, 2.0}}, {"kd", {1.0}}});
    FAIL();
  } catch (const controllers::ParameterError& e) {
    EXPECT_NE(std::string(e.what()).find("'kp' expects 1 or 3"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pkm::sim

namespace pkm::sim {
namespace {

// On a plant that differs from the model only by the estimated parameters (an unknown payload),
// a persistently exciting trajectory drives the estimates to the plant's values.
RunResult run_adaptive(const std::string& robot, const std::string& traj, const std::string& law,
                       const ParameterSet& params, double payload_kg, double payload_inertia,
                       double duration_s) {
  const auto model = robots::make_robot(robot);
  robots::PlantRealism realism;
  realism.payload_mass_kg = payload_kg;
  realism.payload_inertia_kgm2 = payload_inertia;
  robots::PlantDynamics plant(model, model.nominal_parameters(), realism);
  auto trajectory =
      std::make_unique<trajectory::Repeated>(trajectory::make_builtin(traj), duration_s);
  ClosedLoop loop(std::move(plant), controllers::make_controller(law, model, params),
                  std::move(trajectory), model.description().control_rate_hz);
  return loop.run();
}

double estimate(const RunResult& r, const std::string& name) {
  for (const auto& d : r.final_diagnostics)
    if (d.name == name) return d.value;
  ADD_FAILURE() << "no diagnostic " << name;
  return 0;
}

TEST(AdaptiveEstimates, AdaptiveRiseFindsTheDeltaPlateMassWithPayload) {
  const auto r = run_adaptive("delta", "delta_pick_and_place", "adaptive_rise",
                              {{"alpha1", {600.0}},
                               {"ks", {0.43}},
                               {"alpha2", {0.66}},
                               {"beta", {2.0}},
                               {"adaptation_gain", {0.1}},
                               {"estimate_bound", {2.0}}},
                              0.12, 0.0, 20.0);
  const double truth = robots::make_robot("delta").nominal_parameters()[0] + 0.12;
  const double est = estimate(r, "phi_hat[plate_mass_kg]");
  std::printf(
      "[figure] adaptive RISE, Delta +120 g: plate mass estimate %.4f kg, plant %.4f kg (%.1f "
      "%%)\n",
      est, truth, 100 * (est - truth) / truth);
  EXPECT_NEAR(est, truth, 0.15 * truth);
  EXPECT_LE(std::abs(est), 2.0);  // inside its projection bound
}

TEST(AdaptiveEstimates, DcalFindsTheDualVPlatformMassAndInertia) {
  const auto r = run_adaptive("dual_v", "D.1", "dcal",
                              {{"kp", {3500.0}},
                               {"kv", {25.0}},
                               {"lambda", {10.0}},
                               // mass gain 10× Table 6.1's: its regressor column is small
                               // on D.1 (N·m per kg), so 7.5 needs minutes to converge
                               {"adaptation_gain", {75.0, 0.75}}},
                              0.5, 6.25e-4, 20.0);
  const auto phi = robots::make_robot("dual_v").nominal_parameters();
  const double m = estimate(r, "phi_hat[platform_mass_kg]"),
               I = estimate(r, "phi_hat[platform_inertia_kgm2]");
  std::printf(
      "[figure] DCAL, Dual-V +0.5 kg: mass %.4f kg (plant %.4f), inertia %.5f kg·m² (plant %.5f)\n",
      m, phi[0] + 0.5, I, phi[1] + 6.25e-4);
  EXPECT_NEAR(m, phi[0] + 0.5, 0.1 * (phi[0] + 0.5));
  EXPECT_NEAR(I, phi[1] + 6.25e-4, 0.25 * (phi[1] + 6.25e-4));
}

}  // namespace
}  // namespace pkm::sim
