#pragma once
// Gains for the benchmarks, per robot and law. The same approach as sim/test/closed_loop_test.cc
// (joint-space bandwidth ω and the robot's lumped actuator inertia I: kp ≈ I ω², kd ≈ 2 ζ ω I),
// which keeps every law stable on every robot in closed loop; the L1 laws get the parameters
// of controllers/include/pkm/controllers/l1.h scaled the same way. Timing does not depend on the
// values, but sim_bench runs the closed loop for ~20 s and needs a stable, sensible tuning.
#include <cmath>
#include <string_view>
#include <vector>

#include "pkm/controllers/parameters.h"

namespace pkm::bench {

inline const char* thesis_trajectory(std::string_view robot) {
  if (robot == "delta") return "delta_pick_and_place";
  if (robot == "dual_v") return "D.1";
  if (robot == "veloce") return "D.3";
  return "D.4";
}

inline controllers::ParameterSet gains(std::string_view robot, std::string_view law) {
  using controllers::ParameterSet;
  const bool delta = robot == "delta", veloce = robot == "veloce", dual = robot == "dual_v";
  const double I = delta ? 0.02 : veloce ? 0.06 : dual ? 0.1 : 30.0;  // kg·m² or kg
  const double w = 2 * M_PI * (veloce ? 25.0 : 15.0);
  const double kp = I * w * w, kd = 2 * 0.9 * w * I;
  // Adaptation gains per estimated entry (plate mass, then plate inertia where the robot turns).
  const std::vector<double> k_adapt = delta    ? std::vector<double>{0.5}
                                      : veloce ? std::vector<double>{0.5, 1e-3}
                                               : std::vector<double>{0.5, 0.05};
  if (law.rfind("l1", 0) == 0) {
    // Am = −kd (a damping on r), predictor damping and C(s) at the loop bandwidth, σ̂ bounded by a
    // share of the robot's typical effort.
    const double sigma_max = delta ? 10.0 : robot == "arrow" ? 300.0 : 30.0;
    ParameterSet p{{"lambda", {w / 2}},       {"am", {-kd}},
                   {"z", {w}},                {"xi", {1e4}},
                   {"theta_max", {50.0}},     {"sigma_max", {sigma_max}},
                   {"filter_wn", {w}},        {"filter_zeta", {0.9}}};
    if (law == "l1_adaptive_ff") p.set("adaptation_gain", k_adapt);
    return p;
  }
  if (law == "computed_torque") return {{"kp", {w * w}}, {"kd", {2 * 0.9 * w}}};
  if (law.rfind("pd", 0) == 0 || law == "augmented_pd") return {{"kp", {kp}}, {"kd", {kd}}};
  if (law == "dcal")
    return {{"lambda", {w / 2}}, {"kp", {kp / 2}}, {"kv", {kd}}, {"adaptation_gain", k_adapt}};
  if (law == "nonlinear_gain_dcal")
    return {{"lambda", {w / 2}}, {"kp", {kp / 2}},
            {"kv", {kd}},        {"alpha_p", {1.2}},
            {"alpha_v", {1.1}},  {"delta_p", {1e-3}},
            {"delta_v", {1e-2}}, {"adaptation_gain", k_adapt}};
  if (law.rfind("rise", 0) == 0 || law == "adaptive_rise") {
    ParameterSet p{
        {"alpha1", {w}}, {"ks", {kd - 1.0}}, {"alpha2", {w / 4}}, {"beta", {0.01 * kp * 1e-2}}};
    if (law == "adaptive_rise") p.set("adaptation_gain", k_adapt);
    return p;
  }
  return {{"kp", {kp}}, {"kd", {kd}}};  // a law added later: try the PD pair
}

}  // namespace pkm::bench
