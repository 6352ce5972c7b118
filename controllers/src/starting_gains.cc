#include "pkm/controllers/starting_gains.h"

#include <cmath>
#include <vector>

namespace pkm::controllers {

namespace {

// The reference actuator-side inertia: the robot's tuning, else the largest diagonal entry of
// its mass matrix M at home with nominal Φ (kg·m² or kg).
double reference_inertia(const robots::ParallelRobot& robot) {
  const auto& tuning = robot.description().tuning;
  if (tuning.reference_inertia > 0) return tuning.reference_inertia;
  const auto k = robot.kinematics_from_pose(robot.home_pose(), PoseVector::Zero(robot.num_dof()));
  JointMatrix M, C;
  JointVector G;
  robot.joint_space_model(k, robot.nominal_parameters(), M, C, G);
  return M.diagonal().maxCoeff();
}

// Adaptation gains per estimated entry (platform mass, then its inertia where it turns): the
// inertia column of Yd is large (α̈ up to ~75 rad/s² on D.3), so its gain is much smaller, as in
// the thesis's K = 7.5·diag(1, 0.1).
std::vector<double> adaptation_gains(const robots::RobotDescription& d) {
  if (!d.tuning.adaptation_gain.empty()) return d.tuning.adaptation_gain;
  if (d.platform_inertia_parameter < 0) return {0.5};
  return {0.5, 0.05};
}

double l1_value(const robots::RobotDescription& d, std::string_view name, double derived) {
  for (const auto& [n, v] : d.tuning.l1)
    if (n == name) return v;
  return derived;
}

}  // namespace

ParameterSet starting_gains(const robots::ParallelRobot& robot, std::string_view law) {
  const auto& d = robot.description();
  const double I = reference_inertia(robot);
  const double w = 2 * M_PI * (d.tuning.bandwidth_hz > 0 ? d.tuning.bandwidth_hz : 15.0);
  const double kp = I * w * w, kd = 2 * 0.9 * w * I;
  const std::vector<double> k_adapt = adaptation_gains(d);
  if (law == "computed_torque") return {{"kp", {w * w}}, {"kd", {2 * 0.9 * w}}};
  if (law.rfind("pd", 0) == 0 || law == "augmented_pd") return {{"kp", {kp}}, {"kd", {kd}}};
  if (law == "dcal")
    return {{"lambda", {w / 2}}, {"kp", {kp / 2}}, {"kv", {kd}}, {"adaptation_gain", k_adapt}};
  if (law == "nonlinear_gain_dcal")
    return {{"lambda", {w / 2}}, {"kp", {kp / 2}},
            {"kv", {kd}},        {"alpha_p", {1.2}},
            {"alpha_v", {1.1}},  {"delta_p", {1e-3}},
            {"delta_v", {1e-2}}, {"adaptation_gain", k_adapt}};
  if (law.rfind("l1", 0) == 0) {
    // L1's PD part Am r = Am ė + Am Λ e: |Am| = kd, Λ = kp / kd, unless the robot's tuning
    // says (Tables 7.1 / 7.4 on VELOCE and ARROW; Am = −1000 on ARROW, see exp9's tuning note).
    const double lambda = l1_value(d, "lambda", kp / kd);
    ParameterSet p{{"lambda", {lambda}},
                   {"am", {l1_value(d, "am", -kd)}},
                   {"z", {l1_value(d, "z", 100.0 * kd)}},
                   {"xi", {l1_value(d, "xi", 1e3)}},
                   {"theta_max", {l1_value(d, "theta_max", 50.0)}},
                   {"sigma_max", {l1_value(d, "sigma_max", 30.0)}},
                   {"filter_wn", {12.0}},
                   {"filter_zeta", {l1_value(d, "filter_zeta", 0.9)}}};
    if (law == "l1_adaptive_ff") {
      // Θ̂˙ = −K Yd^T r with r = ė + Λ e: scale the DCAL gains (which see ė + (ω/2) e) by the
      // ratio of the error weights so both laws adapt at a comparable rate.
      std::vector<double> k = k_adapt;
      for (double& v : k) v *= (w / 2) / lambda;
      p.set("adaptation_gain", k);
    }
    return p;
  }
  if (law.rfind("rise", 0) == 0 || law == "adaptive_rise") {
    ParameterSet p{
        {"alpha1", {w}}, {"ks", {kd - 1.0}}, {"alpha2", {w / 4}}, {"beta", {0.01 * kp * 1e-2}}};
    if (law == "adaptive_rise") p.set("adaptation_gain", k_adapt);
    return p;
  }
  return {{"kp", {kp}}, {"kd", {kd}}};  // a law added later: start from the PD pair
}

}  // namespace pkm::controllers
