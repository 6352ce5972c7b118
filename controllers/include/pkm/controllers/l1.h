#pragma once
// L1 adaptive control for manipulators [4.19–4.29] (spec §4.6), with nominal feedforward
// [4.30–4.36] (§4.7, thesis contribution 3) and with adaptive feedforward [4.37–4.46] (§4.8,
// contribution 4, "5" in ch. 7). The laws are in l1.cc; this header exposes their factories and
// the low-pass filter C(s) so that its discretisation can be tested on its own.
#include <memory>

#include <Eigen/Core>

#include "pkm/controllers/controller.h"
#include "pkm/controllers/parameters.h"

namespace pkm::controllers {

/// C(s) = ωn² / (s² + 2ζωn s + ωn²) on every channel [4.29]: strictly proper, C(0) = 1, zero
/// initial state. Discretised exactly for an input held constant over each sample (zero-order
/// hold, as the effort it feeds is): x(k+1) = Ad x(k) + Bd u(k) with x = (y, ẏ),
/// Ad = e^{A T}, Bd = A⁻¹(Ad − I)B. The exact discretisation of a stable filter is stable for any
/// T; Ad and Bd are recomputed (no allocation) when T changes.
class SecondOrderLowPass {
 public:
  SecondOrderLowPass() = default;
  /// Requires wn > 0 and zeta > 0 (the laws validate their parameters before building one).
  SecondOrderLowPass(double wn, double zeta, int channels);

  /// Output and rate back to zero.
  void reset() noexcept;
  /// RT. Advances one sample of length dt with input u held constant over it.
  void step(const JointVector& u, double dt) noexcept;
  /// RT. Loads the state (e.g. a hand-over); sizes must match channels().
  void set_state(const JointVector& y, const JointVector& y_dot) noexcept;

  const JointVector& output() const { return y_; }
  const JointVector& rate() const { return y_dot_; }
  int channels() const { return static_cast<int>(y_.size()); }
  double natural_frequency() const { return wn_; }
  double damping() const { return zeta_; }

  /// |C(jω)| and arg C(jω) (rad, in (−π, 0]) of the continuous filter.
  double gain(double omega) const;
  double phase(double omega) const;

 private:
  void discretise(double dt) noexcept;

  double wn_ = 1.0;
  double zeta_ = 1.0;
  double dt_ = 0.0;  // the T that Ad, Bd were computed for (0: none yet)
  Eigen::Matrix2d ad_ = Eigen::Matrix2d::Identity();
  Eigen::Vector2d bd_ = Eigen::Vector2d::Zero();
  JointVector y_, y_dot_;
};

/// RT. e^{A t} of a real 2×2 matrix in closed form (Putzer): with μ = tr A / 2 and
/// δ² = μ² − det A, e^{At} = e^{μt} [c I + s (A − μ I)], c = cosh δt, s = sinh(δt)/δ (cos, sin
/// with ω = √−δ² when δ² < 0). Written to neither overflow nor lose the δ → 0 limit.
Eigen::Matrix2d exp2x2(const Eigen::Matrix2d& a, double t) noexcept;

/// Parameters of the three laws (names exact; "per joint" = n values or one broadcast):
///   "lambda"      Λ > 0, per joint (1/s)              r = (q̇ − q̇d) + Λ (q − qd)     §4.6
///   "am"          Am < 0, per joint (diagonal; N·m·s/rad or N·s/m)  Γ = Am r + Γad  §4.6
///   "z"           Z ≥ 0, per joint (1/s): predictor damping − Z r̃                   [4.26]
///   "xi"          Ξ > 0, scalar: adaptation rate                                    [4.27–4.28]
///   "theta_max"   θmax > 0, per joint: |θ̂_i| ≤ θmax_i
///   "sigma_max"   σmax > 0, per joint: |σ̂_i| ≤ σmax_i (effort units)
///   "filter_wn"   ωn > 0 (rad/s) and "filter_zeta" ζ > 0 of C(s)                    [4.29]
///   "q"           optional, Q > 0 per joint (default 1): Amᵀ P + P Am = −Q, P = Q / (−2 Am)
///   "norm"        optional, reading of ‖r_t‖_L∞: 0 (default) the instantaneous ‖r(t)‖∞,
///                 1 the running sup over [t_reset, t] of ‖r(τ)‖∞ (see l1.cc)
/// l1_adaptive_ff adds ParameterEstimate's "adapt", "adaptation_gain", "initial_estimate",
/// "estimate_bound" (parameter_estimate.h), and all read the base's "project_internal_forces",
/// "handover_time_s" (controller.h). Each factory calls reader.finish(): unknown names throw.
/// Diagnostics: "theta_hat[i]", "sigma_hat[i]" (i = 0…n−1), "r_norm" (the ‖r_t‖ used), and for
/// l1_adaptive_ff the "phi_hat[…]" of ParameterEstimate.
std::unique_ptr<Controller> make_l1(const robots::ParallelRobot& model,
                                    const ParameterReader& reader);
/// Γ = Am r + Γff + Γad, Γff = M(qd) q̈d + C(qd, q̇d) q̇d + G(qd) with the model's nominal Φ.
std::unique_ptr<Controller> make_l1_nominal_ff(const robots::ParallelRobot& model,
                                               const ParameterReader& reader);
/// Γ = Am r + Yd Θ̂ + Γad, Θ̂˙ = −K Ydᵀ r (projected, ParameterEstimate).
std::unique_ptr<Controller> make_l1_adaptive_ff(const robots::ParallelRobot& model,
                                                const ParameterReader& reader);

}  // namespace pkm::controllers
