#include "pkm/controllers/starting_gains.h"

#include <cmath>
#include <vector>

namespace pkm::controllers {

ParameterSet starting_gains(std::string_view robot, std::string_view law) {
  const bool delta = robot == "delta", veloce = robot == "veloce", dual = robot == "dual_v";
  const double I = delta ? 0.02 : veloce ? 0.06 : dual ? 0.1 : 30.0;  // kg·m² or kg
  const double w = 2 * M_PI * (veloce ? 25.0 : 15.0);
  const double kp = I * w * w, kd = 2 * 0.9 * w * I;
  // Adaptation gains per estimated entry (plate mass, then plate inertia where the robot turns):
  // the inertia column of Yd is large (α̈ up to ~75 rad/s² on D.3), so its gain is much smaller,
  // as in the thesis's K = 7.5·diag(1, 0.1).
  const std::vector<double> k_adapt = delta    ? std::vector<double>{0.5}
                                      : veloce ? std::vector<double>{0.5, 1e-3}
                                               : std::vector<double>{0.5, 0.05};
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
    // L1's PD part Am r = Am ė + Am Λ e: |Am| = kd, Λ = kp / kd; Tables 7.1 / 7.4 on VELOCE and
    // ARROW (Am = −1000 on ARROW, see exp9's tuning note).
    const bool arrow = robot == "arrow";
    const double am = veloce ? -6.0 : arrow ? -1000.0 : -kd;
    const double lambda = veloce ? 650.0 : arrow ? 725.0 : kp / kd;
    ParameterSet p{{"lambda", {lambda}},
                   {"am", {am}},
                   {"z",
                    {veloce  ? 600.0
                     : arrow ? 5765.0
                             : 100.0 * kd}},
                   {"xi", {veloce || arrow ? 1e6 : 1e3}},
                   {"theta_max", {arrow ? 35.0 : 50.0}},
                   {"sigma_max", {arrow ? 35.0 : 30.0}},
                   {"filter_wn", {12.0}},
                   {"filter_zeta", {arrow ? 0.7 : 0.9}}};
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
