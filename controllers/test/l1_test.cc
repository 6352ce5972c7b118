// Tests of the L1 laws (l1.h): the filter C(s) and the 2×2 exponential the discretisation rests
// on, closed loops on the simulated plants (VELOCE D.3 at 10 kHz, ARROW D.4 at 5 kHz), the
// real-time contract (no allocation, invalid input) and the parameter checks.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pkm/controllers/l1.h"
#include "pkm/controllers/parameters.h"
#include "pkm/references/joint_reference.h"
#include "pkm/robots/catalogue.h"
#include "pkm/robots/plant_dynamics.h"
#include "pkm/testing/allocation_counter.h"
#include "pkm/trajectory/builtin.h"

namespace pkm::controllers {
namespace {

using robots::GeometryStatus;

// Table 7.1 (VELOCE) as we read it: Λ = 10·65 = 650 and Am = −6, the reading under which the L1's
// own PD part Am r = Am ė + Am Λ e equals the table's PD (Kp = 39e2, Kd = 6); Z = 6e3, Ξ = 1e6,
// θmax = 50, σmax = 30, C(s) = 144/(s² + 21.6 s + 144) → ωn = 12, ζ = 0.9.
ParameterSet veloce_thesis_gains() {
  return {{"lambda", {650.0}},   {"am", {-6.0}},        {"z", {6000.0}},
          {"xi", {1e6}},         {"theta_max", {50.0}}, {"sigma_max", {30.0}},
          {"filter_wn", {12.0}}, {"filter_zeta", {0.9}}};
}

// Table 7.4 (ARROW) except Am: λ = 725, Z = 5765, Ξ = 1e6, θb = σb = 35, C(s) =
// 144/(s² + 16.8 s + 144); Am = −1000 instead of −235 (see ArrowAdaptiveFeedforwardD4).
ParameterSet arrow_gains() {
  return {{"lambda", {725.0}},   {"am", {-1000.0}},     {"z", {5765.0}},
          {"xi", {1e6}},         {"theta_max", {35.0}}, {"sigma_max", {35.0}},
          {"filter_wn", {12.0}}, {"filter_zeta", {0.7}}};
}

using Factory = std::unique_ptr<Controller> (*)(const robots::ParallelRobot&,
                                                const ParameterReader&);

std::unique_ptr<Controller> make(Factory factory, const std::string& law,
                                 const robots::ParallelRobot& model, const ParameterSet& set) {
  const ParameterReader reader(law, set);
  return factory(model, reader);
}

// ---- 1. C(s) ----------------------------------------------------------------------------------

// Steady-state gain and phase of the discretised filter driven by sin(ωt) (sampled and held),
// from the first Fourier coefficients over whole periods after the transient has died out.
void measure_response(double wn, double zeta, double omega, double dt, double& gain,
                      double& phase) {
  SecondOrderLowPass filter(wn, zeta, 1);
  JointVector u(1);
  const double settle = 12.0 / (zeta * wn);  // e^{−12}: transient below 1e-5
  const double period = 2.0 * M_PI / omega;
  const long settle_steps = std::lround(std::ceil(settle / period) * period / dt);
  const long steps = std::lround(2.0 * period / dt);  // two whole periods
  double s = 0.0, c = 0.0;
  for (long k = 0; k < settle_steps + steps; ++k) {
    const double t = k * dt;
    if (k >= settle_steps) {  // y(t_k) against the input phase at t_k
      s += filter.output()[0] * std::sin(omega * t);
      c += filter.output()[0] * std::cos(omega * t);
    }
    u[0] = std::sin(omega * t);
    filter.step(u, dt);
  }
  s *= 2.0 / steps;
  c *= 2.0 / steps;
  gain = std::hypot(s, c);
  phase = std::atan2(c, s);  // y ≈ g sin(ωt + φ) = g cos φ sin ωt + g sin φ cos ωt
}

TEST(L1Filter, MatchesContinuousFrequencyResponse) {
  constexpr double kDt = 1e-4;
  for (const double zeta : {0.9, 0.7}) {  // Tables 7.1 and 7.4
    const SecondOrderLowPass reference(12.0, zeta, 1);
    for (const double omega : {0.5, 2.0, 12.0, 50.0}) {
      double gain = 0.0, phase = 0.0;
      measure_response(12.0, zeta, omega, kDt, gain, phase);
      std::printf("zeta %.1f, ω %5.1f rad/s: gain %.5f (|C(jω)| %.5f), phase %8.3f° (%8.3f°)\n",
                  zeta, omega, gain, reference.gain(omega), phase * 180.0 / M_PI,
                  reference.phase(omega) * 180.0 / M_PI);
      EXPECT_NEAR(gain / reference.gain(omega), 1.0, 0.02) << "zeta " << zeta << " ω " << omega;
      EXPECT_NEAR((phase - reference.phase(omega)) * 180.0 / M_PI, 0.0, 2.0)
          << "zeta " << zeta << " ω " << omega;
    }
  }
  // The analytic response itself: 144/(s² + 21.6 s + 144) at ω = 12 is 1/(j·1.8).
  const SecondOrderLowPass c(12.0, 0.9, 1);
  EXPECT_NEAR(c.gain(12.0), 1.0 / 1.8, 1e-12);
  EXPECT_NEAR(c.phase(12.0), -M_PI / 2.0, 1e-12);
}

TEST(L1Filter, UnitDcGainAndZeroInitialState) {
  SecondOrderLowPass filter(12.0, 0.9, 3);
  EXPECT_EQ(filter.output(), JointVector::Zero(3));
  JointVector u(3);
  u << 1.0, -2.5, 0.0;
  for (int k = 0; k < 30000; ++k) filter.step(u, 1e-4);  // 3 s ≫ 1/(ζωn) = 0.09 s
  EXPECT_NEAR(filter.output()[0], 1.0, 1e-9);
  EXPECT_NEAR(filter.output()[1], -2.5, 1e-9);
  EXPECT_EQ(filter.output()[2], 0.0);
  EXPECT_NEAR(filter.rate()[0], 0.0, 1e-9);
  filter.reset();
  EXPECT_EQ(filter.output(), JointVector::Zero(3));
}

TEST(L1Filter, ExactForPiecewiseConstantInput) {
  // ZOH discretisation is exact for a held input: 1000 steps of 1e-4 s equal one step of 0.1 s.
  SecondOrderLowPass fine(12.0, 0.9, 1), coarse(12.0, 0.9, 1);
  JointVector u = JointVector::Constant(1, 3.0);
  for (int k = 0; k < 1000; ++k) fine.step(u, 1e-4);
  coarse.step(u, 0.1);
  EXPECT_NEAR(fine.output()[0], coarse.output()[0], 1e-11);
  EXPECT_NEAR(fine.rate()[0], coarse.rate()[0], 1e-10);
  // Step response of ωn²/(s² + 2ζωn s + ωn²) at t = 0.1 s, closed form (ζ < 1).
  const double wn = 12.0, z = 0.9, wd = wn * std::sqrt(1 - z * z), t = 0.1;
  const double y = 1.0 - std::exp(-z * wn * t) *
                             (std::cos(wd * t) + z / std::sqrt(1 - z * z) * std::sin(wd * t));
  EXPECT_NEAR(coarse.output()[0], 3.0 * y, 1e-12);
}

// exp(A t) by scaling and squaring of a Taylor series (independent of exp2x2's closed form).
Eigen::Matrix2d exp_reference(const Eigen::Matrix2d& a, double t) {
  int squarings = 0;
  Eigen::Matrix2d x = a * t;
  while (x.cwiseAbs().maxCoeff() > 0.1) {
    x /= 2.0;
    ++squarings;
  }
  Eigen::Matrix2d sum = Eigen::Matrix2d::Identity(), term = Eigen::Matrix2d::Identity();
  for (int k = 1; k < 25; ++k) {
    term = term * x / k;
    sum += term;
  }
  for (int i = 0; i < squarings; ++i) sum = sum * sum;
  return sum;
}

TEST(L1Exp, MatchesSeriesOnAllEigenvalueCases) {
  struct Case {
    Eigen::Matrix2d a;
    double t;
  };
  std::vector<Case> cases;
  Eigen::Matrix2d a;
  a << -6006.0, -1.0, 8.4e4, 0.0;  // the adaptation system of Table 7.1: real, stiff
  cases.push_back({a, 1e-4});
  cases.push_back({a, 1e-3});
  a << -6.0, -1.0, 8.4e4, 0.0;  // Z = 0: lightly damped complex pair
  cases.push_back({a, 1e-4});
  a << -2.0, -1.0, 1.0, 0.0;  // repeated eigenvalue −1 (δ = 0)
  cases.push_back({a, 0.5});
  a << -2.0, -1.0, 1.0 + 1e-14, 0.0;  // nearly repeated, both sides of δ² = 0
  cases.push_back({a, 0.5});
  a << -2.0, -1.0, 1.0 - 1e-14, 0.0;
  cases.push_back({a, 0.5});
  a << 0.0, 1.0, -144.0, -21.6;  // C(s) of Table 7.1
  cases.push_back({a, 1e-4});
  for (const auto& c : cases) {
    const Eigen::Matrix2d expected = exp_reference(c.a, c.t);
    const Eigen::Matrix2d got = exp2x2(c.a, c.t);
    EXPECT_LT((got - expected).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + expected.cwiseAbs().maxCoeff()))
        << "A =\n"
        << c.a << "\nt = " << c.t << "\ngot\n"
        << got << "\nexpected\n"
        << expected;
  }
}

// ---- closed loops on the simulated plant ----------------------------------------------------

struct LoopSetup {
  std::string robot = "veloce";
  std::string trajectory = "D.3";
  Factory factory = &make_l1;
  std::string law = "l1";
  ParameterSet parameters;
  double dt = 1e-4;
  double duration = 2.0;
  double plate_mass_factor = 1.2;  // the plant's plate is 20 % heavier than the model's
  double viscous_friction = 0.05;  // N·m·s/rad (rotary) or N·s/m (linear)
};

struct LoopResult {
  bool completed = false;
  std::string failure;
  double rmse = 0.0;            // RMSE_J over all samples and joints [5.9], rad or m
  double max_abs_error = 0.0;   // max_k max_i |qd − q|
  double max_abs_effort = 0.0;  // max_k max_i |Γ_i|
  double max_effort_ratio = 0.0;
  bool estimates_within_bounds = true;  // θ̂, σ̂ and Φ̂ at every sample
  double pinned_fraction = 0.0;         // samples with some θ̂_i or σ̂_i at its bound
  std::vector<double> min_diagnostic, max_diagnostic;
  std::vector<std::string> diagnostic_names;
};

double per_joint_or_scalar(const ParameterSet& set, const std::string& name, int i) {
  const auto& v = set.values().at(name);
  return v.size() == 1 ? v[0] : v[i];
}

// The plant: the same geometry with link inertia, viscous friction and the plate-mass error;
// measured q = IK(X), q̇ = Jm Ẋ from the plant state (noise-free sensors).
LoopResult run_closed_loop(const LoopSetup& s) {
  LoopResult out;
  const robots::ParallelRobot model = robots::make_robot(s.robot);
  const int n = model.num_actuators();
  ParameterVector phi = model.nominal_parameters();
  phi[model.description().platform_mass_parameter] *= s.plate_mass_factor;
  robots::PlantRealism realism;
  realism.link_inertia = true;
  realism.viscous_friction = JointVector::Constant(n, s.viscous_friction);
  const robots::PlantDynamics plant(model, phi, realism);
  const auto trajectory = trajectory::make_builtin(s.trajectory);
  auto controller = make(s.factory, s.law, model, s.parameters);

  const auto diagnostics = controller->diagnostics();
  const std::size_t nd = diagnostics.size();
  out.min_diagnostic.assign(nd, INFINITY);
  out.max_diagnostic.assign(nd, -INFINITY);
  std::vector<double> bound(nd, INFINITY);
  std::vector<bool> l1_estimate(nd, false);
  for (std::size_t d = 0; d < nd; ++d) {
    const std::string& name = diagnostics[d].name;
    out.diagnostic_names.push_back(name);
    for (int i = 0; i < n; ++i) {
      if (name == "theta_hat[" + std::to_string(i) + "]") {
        bound[d] = per_joint_or_scalar(s.parameters, "theta_max", i);
        l1_estimate[d] = true;
      } else if (name == "sigma_hat[" + std::to_string(i) + "]") {
        bound[d] = per_joint_or_scalar(s.parameters, "sigma_max", i);
        l1_estimate[d] = true;
      }
    }
    for (int p = 0; p < model.num_parameters(); ++p)  // ParameterEstimate's default bound
      if (name == "phi_hat[" + model.description().parameter_names[p] + "]")
        bound[d] = 10.0 * std::abs(model.nominal_parameters()[p]) + 1.0;
  }

  robots::PlantState state;
  state.X = model.pose_from_offset(trajectory->sample(0.0).position);
  state.X_dot = PoseVector::Zero(model.num_dof());
  references::JointReference reference;
  robots::Kinematics desired, measured;
  JointVector effort;
  const JointVector limits = model.effort_limits();
  const long steps = std::lround(s.duration / s.dt);
  double sum_squares = 0.0;
  long pinned = 0;
  for (long k = 0; k < steps; ++k) {
    const double t = k * s.dt;
    if (references::joint_reference(model, trajectory->sample(t), reference, desired) !=
        GeometryStatus::kOk) {
      out.failure = "reference at t = " + std::to_string(t);
      return out;
    }
    if (model.try_kinematics_from_pose(state.X, state.X_dot, measured) != GeometryStatus::kOk) {
      out.failure = "plant kinematics at t = " + std::to_string(t);
      return out;
    }
    const ControlInput in{t, &measured.q, &measured.q_dot, &measured, &reference, &desired};
    if (controller->step(in, s.dt, effort) != StepResult::kOk || !effort.allFinite()) {
      out.failure = "controller step at t = " + std::to_string(t);
      return out;
    }
    const JointVector e = reference.q - measured.q;
    sum_squares += e.squaredNorm();
    out.max_abs_error = std::max(out.max_abs_error, e.lpNorm<Eigen::Infinity>());
    out.max_abs_effort = std::max(out.max_abs_effort, effort.lpNorm<Eigen::Infinity>());
    out.max_effort_ratio =
        std::max(out.max_effort_ratio, effort.cwiseAbs().cwiseQuotient(limits).maxCoeff());
    bool at_bound = false;
    for (std::size_t d = 0; d < nd; ++d) {
      const double v = controller->diagnostics()[d].value;
      out.min_diagnostic[d] = std::min(out.min_diagnostic[d], v);
      out.max_diagnostic[d] = std::max(out.max_diagnostic[d], v);
      if (!(std::abs(v) <= bound[d])) out.estimates_within_bounds = false;
      if (l1_estimate[d] && std::abs(v) >= bound[d] * (1.0 - 1e-12)) at_bound = true;
    }
    pinned += at_bound;
    if (plant.step(state, effort, s.dt) != GeometryStatus::kOk) {
      out.failure = "plant step at t = " + std::to_string(t);
      return out;
    }
  }
  out.rmse = std::sqrt(sum_squares / static_cast<double>(steps));
  out.pinned_fraction = static_cast<double>(pinned) / static_cast<double>(steps);
  out.completed = true;
  return out;
}

void print(const char* label, const LoopResult& r) {
  std::printf("%s: RMSE_J %.4g, max |e| %.4g, max |Γ| %.4g (%.1f %% of limit), at bound %.2f %%\n",
              label, r.rmse, r.max_abs_error, r.max_abs_effort, 100.0 * r.max_effort_ratio,
              100.0 * r.pinned_fraction);
}

// 2. L1 with the thesis gains on the VELOCE plant (20 % heavier plate, forearm inertia, viscous
// friction), the first 2 s of D.3 at the thesis's 10 kHz. Measured (RelWithDebInfo): RMSE_J
// 2.70e-3 rad (0.155°), max |e| 3.6e-3 rad, max |Γ| 16.2 N·m (12.8 % of 127), θ̂/σ̂ at a bound in
// 0.1 % of the samples; the same law with adaptation off (Ξ → 0, i.e. the PD Am r alone) gives
// 3.01e-3 rad. Bounds: the law must beat its own PD part, and 3e-3 rad is the PD part's figure
// (Kp = |Am| Λ = 3900 N·m/rad against ≈ 12 N·m of unmodelled dynamics gives ~3e-3 rad).
TEST(L1ClosedLoop, VeloceD3WithThesisGains) {
  LoopSetup setup;
  setup.parameters = veloce_thesis_gains();
  const LoopResult l1 = run_closed_loop(setup);
  ASSERT_TRUE(l1.completed) << l1.failure;
  print("l1", l1);
  setup.parameters.set("xi", {1e-9});  // adaptation off: the PD part Am r alone
  const LoopResult pd_part = run_closed_loop(setup);
  ASSERT_TRUE(pd_part.completed) << pd_part.failure;
  print("l1 without adaptation", pd_part);

  EXPECT_LT(l1.rmse, 3.0e-3);
  EXPECT_LT(l1.max_abs_error, 4.0e-3);
  EXPECT_LT(l1.rmse, pd_part.rmse);  // the adaptation helps
  EXPECT_LT(l1.max_abs_effort, 127.0);
  EXPECT_TRUE(l1.estimates_within_bounds);
  // A sign slip in [4.27–4.28] drives θ̂, σ̂ to their bounds (and this loop unstable).
  EXPECT_LT(l1.pinned_fraction, 0.01);
  // The estimates do move (θ̂, σ̂ start at 0).
  for (std::size_t d = 0; d < l1.diagnostic_names.size(); ++d) {
    if (l1.diagnostic_names[d].rfind("sigma_hat", 0) == 0) {
      EXPECT_GT(l1.max_diagnostic[d] - l1.min_diagnostic[d], 1.0) << l1.diagnostic_names[d];
    }
  }
}

// 3. Nominal feedforward carries the known dynamics (M(qd) q̈d + …), leaving the L1 loop only the
// model error: measured RMSE_J 3.4e-4 rad against 2.7e-3 rad without it.
TEST(L1ClosedLoop, NominalFeedforwardTracksBetter) {
  LoopSetup setup;
  setup.parameters = veloce_thesis_gains();
  const LoopResult l1 = run_closed_loop(setup);
  setup.factory = &make_l1_nominal_ff;
  setup.law = "l1_nominal_ff";
  const LoopResult ff = run_closed_loop(setup);
  ASSERT_TRUE(l1.completed) << l1.failure;
  ASSERT_TRUE(ff.completed) << ff.failure;
  print("l1", l1);
  print("l1_nominal_ff", ff);
  EXPECT_LT(ff.rmse, l1.rmse);
  EXPECT_LT(ff.rmse, 1e-3);
  EXPECT_LT(ff.max_abs_effort, 127.0);
  EXPECT_TRUE(ff.estimates_within_bounds);
}

// The exact discretisation keeps the loop stable where explicit Euler is not: at 1 kHz the
// predictor's |Am − Z| T = 6 (Euler needs < 2). Measured RMSE_J 2.73e-3 rad, as at 10 kHz.
TEST(L1ClosedLoop, StableAtOneKilohertzWithStiffPredictor) {
  LoopSetup setup;
  setup.parameters = veloce_thesis_gains();
  setup.dt = 1e-3;
  const LoopResult r = run_closed_loop(setup);
  ASSERT_TRUE(r.completed) << r.failure;
  print("l1 at 1 kHz", r);
  EXPECT_LT(r.rmse, 3.0e-3);
  EXPECT_LT(r.max_abs_effort, 127.0);
  EXPECT_LT(r.pinned_fraction, 0.01);
}

// The running-sup reading of ‖r_t‖_L∞ ("norm" = 1) is non-decreasing and also tracks.
TEST(L1ClosedLoop, RunningSupNorm) {
  LoopSetup setup;
  setup.parameters = veloce_thesis_gains();
  setup.parameters.set("norm", {1.0});
  setup.duration = 1.0;
  const LoopResult r = run_closed_loop(setup);
  ASSERT_TRUE(r.completed) << r.failure;
  print("l1 norm=1", r);
  EXPECT_LT(r.rmse, 3.0e-3);
  EXPECT_TRUE(r.estimates_within_bounds);
}

// 4. L1 + adaptive feedforward on ARROW (all four parameters adapted from 0, K = diag(1, 1, 1,
// 0.005) as Table 7.4), the first 9 s of D.4 (translations, then the first ±45° turns) at 5 kHz.
// Am: Table 7.4's −235 gives the PD part Am r a damping ratio of only ≈ 0.05 on ARROW's ≈ 35 kg
// joint inertia, and with it the desired-compensation law Θ̂˙ = −K Ydᵀ r drifts (platform mass
// estimate negative) and the loop degrades after ~8 s, also on a plant equal to the model and
// with Ξ → 0 — a property of that gain pair, not of the L1 part. Am = −1000 (ζ ≈ 0.1).
// Measured: RMSE_J 2.06e-4 m with adaptive FF, 3.56e-4 m with L1 alone; max |Γ| 397 N (15.9 %).
TEST(L1ClosedLoop, ArrowAdaptiveFeedforwardD4) {
  LoopSetup setup;
  setup.robot = "arrow";
  setup.trajectory = "D.4";
  setup.dt = 1.0 / 5000.0;
  setup.duration = 9.0;
  setup.parameters = arrow_gains();
  const LoopResult l1 = run_closed_loop(setup);
  setup.factory = &make_l1_adaptive_ff;
  setup.law = "l1_adaptive_ff";
  setup.parameters.set("adapt", {1, 1, 1, 1});
  setup.parameters.set("adaptation_gain", {1, 1, 1, 0.005});
  const LoopResult aff = run_closed_loop(setup);
  ASSERT_TRUE(l1.completed) << l1.failure;
  ASSERT_TRUE(aff.completed) << aff.failure;
  print("arrow l1", l1);
  print("arrow l1_adaptive_ff", aff);
  EXPECT_TRUE(aff.estimates_within_bounds);
  EXPECT_LT(aff.pinned_fraction, 0.01);
  EXPECT_LT(aff.rmse, 4e-4);
  EXPECT_LT(aff.max_abs_error, 1e-3);
  EXPECT_LT(aff.max_abs_effort, 2500.0);
  EXPECT_LT(aff.rmse, l1.rmse);
  // The platform mass estimate (from 0) moves towards the plant's (≈ 18.8 kg) and stays positive.
  const auto it = std::find(aff.diagnostic_names.begin(), aff.diagnostic_names.end(),
                            "phi_hat[platform_mass_kg]");
  ASSERT_NE(it, aff.diagnostic_names.end());
  const std::size_t d = static_cast<std::size_t>(it - aff.diagnostic_names.begin());
  EXPECT_GT(aff.max_diagnostic[d], 5.0);
  EXPECT_GE(aff.min_diagnostic[d], 0.0);
}

// ---- real-time contract -------------------------------------------------------------------------

struct Sample {
  robots::ParallelRobot model;
  references::JointReference reference;
  robots::Kinematics desired, measured;
  JointVector q, q_dot;
  ControlInput input() const { return {0.1, &q, &q_dot, &measured, &reference, &desired}; }
};

// A reference and a slightly perturbed measured state at t = 0.3 s of the robot's trajectory.
Sample make_sample(const std::string& robot, const std::string& trajectory_name) {
  Sample s{robots::make_robot(robot), {}, {}, {}, {}, {}};
  const auto trajectory = trajectory::make_builtin(trajectory_name);
  EXPECT_EQ(references::joint_reference(s.model, trajectory->sample(0.3), s.reference, s.desired),
            GeometryStatus::kOk);
  PoseVector X = s.reference.X, X_dot = s.reference.X_dot;
  X[0] += 1e-3;
  X_dot[1] -= 1e-2;
  EXPECT_EQ(s.model.try_kinematics_from_pose(X, X_dot, s.measured), GeometryStatus::kOk);
  s.q = s.measured.q;
  s.q_dot = s.measured.q_dot;
  return s;
}

TEST(L1RealTime, NoAllocationInStep) {
  struct Case {
    Factory factory;
    const char* law;
    const char* robot;
    const char* trajectory;
  };
  for (const Case& c : {Case{&make_l1, "l1", "veloce", "D.3"},
                        Case{&make_l1_nominal_ff, "l1_nominal_ff", "veloce", "D.3"},
                        Case{&make_l1_adaptive_ff, "l1_adaptive_ff", "arrow", "D.4"},
                        Case{&make_l1, "l1", "arrow", "D.4"}}) {
    const Sample s = make_sample(c.robot, c.trajectory);
    const ParameterSet set =
        std::string(c.robot) == "arrow" ? arrow_gains() : veloce_thesis_gains();
    auto law = make(c.factory, c.law, s.model, set);
    JointVector effort;
    const ControlInput in = s.input();
    int failures = 0;
    const std::size_t before = testing::allocation_count();
    for (int k = 0; k < 1000; ++k) failures += law->step(in, 1e-4, effort) != StepResult::kOk;
    law->reset();
    failures += law->step(in, 2e-4, effort) != StepResult::kOk;  // new dt: re-discretises
    const std::size_t after = testing::allocation_count();
    EXPECT_EQ(after - before, 0u) << c.law << " on " << c.robot;
    // The counter is live: building a law allocates (diagnostic names, the model copy).
    auto another = make(c.factory, c.law, s.model, set);
    EXPECT_GT(testing::allocation_count(), after);
    EXPECT_EQ(failures, 0) << c.law << " on " << c.robot;
    EXPECT_TRUE(effort.allFinite());
  }
}

TEST(L1RealTime, InvalidInputGivesZeroEffort) {
  Sample s = make_sample("veloce", "D.3");
  auto law = make(&make_l1, "l1", s.model, veloce_thesis_gains());
  JointVector effort = JointVector::Constant(4, 7.0);
  s.q[2] = NAN;
  EXPECT_EQ(law->step(s.input(), 1e-4, effort), StepResult::kInvalidInput);
  EXPECT_EQ(effort, JointVector::Zero(4));
  s.q = s.measured.q;
  s.q_dot = JointVector::Constant(3, 0.0);  // wrong size
  effort.setConstant(4, 7.0);
  EXPECT_EQ(law->step(s.input(), 1e-4, effort), StepResult::kInvalidInput);
  EXPECT_EQ(effort, JointVector::Zero(4));
  s.q_dot = s.measured.q_dot;
  s.q_dot[0] = INFINITY;
  EXPECT_EQ(law->step(s.input(), 1e-4, effort), StepResult::kInvalidInput);
  EXPECT_EQ(effort, JointVector::Zero(4));
  s.q_dot = s.measured.q_dot;
  EXPECT_EQ(law->step(s.input(), 1e-4, effort), StepResult::kOk);
  EXPECT_TRUE(effort.allFinite());
}

TEST(L1RealTime, ResetRestoresInitialState) {
  const Sample s = make_sample("arrow", "D.4");
  ParameterSet set = arrow_gains();
  set.set("adapt", {1, 1, 1, 1});
  auto law = make(&make_l1_adaptive_ff, "l1_adaptive_ff", s.model, set);
  std::vector<JointVector> first, second;
  JointVector effort;
  for (int k = 0; k < 200; ++k) {
    ASSERT_EQ(law->step(s.input(), 2e-4, effort), StepResult::kOk);
    first.push_back(effort);
  }
  // The estimates moved (the measured state is off the reference) …
  double moved = 0.0;
  for (const auto& d : law->diagnostics())
    if (d.name != "r_norm") moved += std::abs(d.value);
  EXPECT_GT(moved, 0.0);
  law->reset();
  for (int k = 0; k < 200; ++k) {
    ASSERT_EQ(law->step(s.input(), 2e-4, effort), StepResult::kOk);
    second.push_back(effort);
  }
  // … and after reset() the same inputs give the same efforts.
  for (int k = 0; k < 200; ++k) EXPECT_EQ(first[k], second[k]) << "sample " << k;
}

TEST(L1Diagnostics, NamesPerJointAndEstimate) {
  const auto model = robots::make_robot("veloce");
  auto l1 = make(&make_l1, "l1", model, veloce_thesis_gains());
  std::vector<std::string> names;
  for (const auto& d : l1->diagnostics()) names.push_back(d.name);
  const std::vector<std::string> expected = {"theta_hat[0]", "theta_hat[1]", "theta_hat[2]",
                                             "theta_hat[3]", "sigma_hat[0]", "sigma_hat[1]",
                                             "sigma_hat[2]", "sigma_hat[3]", "r_norm"};
  EXPECT_EQ(names, expected);
  EXPECT_EQ(l1->law(), "l1");
  EXPECT_EQ(make(&make_l1_nominal_ff, "l1_nominal_ff", model, veloce_thesis_gains())->law(),
            "l1_nominal_ff");

  ParameterSet set = veloce_thesis_gains();
  set.set("adapt", {1, 1, 0, 0});
  auto aff = make(&make_l1_adaptive_ff, "l1_adaptive_ff", model, set);
  EXPECT_EQ(aff->law(), "l1_adaptive_ff");
  names.clear();
  for (const auto& d : aff->diagnostics()) names.push_back(d.name);
  ASSERT_EQ(names.size(), 11u);
  EXPECT_EQ(names[0], "phi_hat[" + model.description().parameter_names[0] + "]");
  EXPECT_EQ(names[1], "phi_hat[" + model.description().parameter_names[1] + "]");
  EXPECT_EQ(names.back(), "r_norm");
}

// ---- 6. parameter checks
// -------------------------------------------------------------------------

// what() of the ParameterError thrown by building `law` from `set` (empty if none).
std::string error_of(Factory factory, const std::string& law, const ParameterSet& set,
                     const std::string& robot = "veloce") {
  try {
    make(factory, law, robots::make_robot(robot), set);
  } catch (const ParameterError& e) {
    return e.what();
  }
  return "";
}

TEST(L1Parameters, RejectsBadValues) {
  const auto has = [](const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
  };
  struct Bad {
    const char* parameter;
    std::vector<double> value;
  };
  for (const Bad& bad :
       {Bad{"am", {6.0}}, Bad{"am", {-6.0, -6.0, 0.0, -6.0}}, Bad{"lambda", {0.0}},
        Bad{"z", {-1.0}}, Bad{"xi", {-1e6}}, Bad{"theta_max", {0.0}}, Bad{"sigma_max", {-30.0}},
        Bad{"filter_wn", {0.0}}, Bad{"filter_zeta", {-0.9}}, Bad{"q", {0.0}}, Bad{"norm", {2.0}}}) {
    ParameterSet set = veloce_thesis_gains();
    set.set(bad.parameter, bad.value);
    const std::string what = error_of(&make_l1, "l1", set);
    EXPECT_TRUE(has(what, "l1") && has(what, std::string("'") + bad.parameter + "'"))
        << bad.parameter << ": \"" << what << "\"";
  }
  // The offending value is named: am = 6.
  ParameterSet positive_am = veloce_thesis_gains();
  positive_am.set("am", {6.0});
  EXPECT_TRUE(has(error_of(&make_l1_nominal_ff, "l1_nominal_ff", positive_am), "6"));
  EXPECT_TRUE(has(error_of(&make_l1_nominal_ff, "l1_nominal_ff", positive_am), "l1_nominal_ff"));

  // Wrong vector size: VELOCE has 4 actuators.
  ParameterSet wrong_size = veloce_thesis_gains();
  wrong_size.set("lambda", {650.0, 650.0, 650.0});
  const std::string size_error = error_of(&make_l1, "l1", wrong_size);
  EXPECT_TRUE(has(size_error, "l1") && has(size_error, "lambda")) << size_error;

  // Unknown name (a typo) is rejected by the factory's reader.finish().
  ParameterSet typo = veloce_thesis_gains();
  typo.set("sigma_mx", {30.0});
  const std::string typo_error = error_of(&make_l1_adaptive_ff, "l1_adaptive_ff", typo);
  EXPECT_TRUE(has(typo_error, "l1_adaptive_ff") && has(typo_error, "sigma_mx")) << typo_error;
  // The adaptive-FF parameters are unknown to the plain law.
  ParameterSet foreign = veloce_thesis_gains();
  foreign.set("adaptation_gain", {1.0});
  EXPECT_TRUE(has(error_of(&make_l1, "l1", foreign), "adaptation_gain"));

  // A missing required parameter.
  ParameterSet missing = veloce_thesis_gains();
  ParameterSet without_xi;
  for (const auto& [name, values] : missing.values())
    if (name != "xi") without_xi.set(name, values);
  EXPECT_TRUE(has(error_of(&make_l1, "l1", without_xi), "xi"));

  // The good set builds all three laws.
  EXPECT_EQ(error_of(&make_l1, "l1", veloce_thesis_gains()), "");
  EXPECT_EQ(error_of(&make_l1_nominal_ff, "l1_nominal_ff", veloce_thesis_gains()), "");
  EXPECT_EQ(error_of(&make_l1_adaptive_ff, "l1_adaptive_ff", arrow_gains(), "arrow"), "");
}

}  // namespace
}  // namespace pkm::controllers
