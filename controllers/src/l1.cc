// L1 adaptive control for manipulators [4.19–4.29], with nominal feedforward [4.30–4.36] and
// with adaptive feedforward [4.37–4.46] (spec §4.6–4.8).
//
// ---- Signs (checked with the Lyapunov function, not taken from the print) -------------------
// r = (q̇ − q̇d) + Λ (q − qd) is actual − desired (§4.6). The plant's effort enters with a positive
// gain (M q̈ + C q̇ + G + Γd = Γ, M > 0), so Γ = Am r with Am < 0 opposes r: M ṙ ≈ Am r + …
// [4.24] lumps everything else (including the input gain M⁻¹ ≠ I, the unmodelled dynamics and,
// without feedforward, the whole of M q̈d + C q̇d + G) into η with the unit-gain reading
//   ṙ = Am r + Γad − η,   η = θ ‖r_t‖ + σ.
// Predictor [4.26]: r̂˙ = Am r̂ + Γad − η̂ − Z r̃,  η̂ = θ̂ ‖r_t‖ + σ̂,  r̃ = r̂ − r.
// Error: r̃˙ = (Am − Z) r̃ − θ̃ ρ − σ̃ with θ̃ = θ̂ − θ, σ̃ = σ̂ − σ, ρ = ‖r_t‖.
// V = r̃ᵀ P r̃ + (θ̃ᵀθ̃ + σ̃ᵀσ̃)/Ξ, Amᵀ P + P Am = −Q:
//   V̇ = −r̃ᵀ (Q + 2 P Z) r̃ + 2 θ̃ᵀ (θ̂˙/Ξ − P r̃ ρ) + 2 σ̃ᵀ (σ̂˙/Ξ − P r̃) − 2 (θ̃ᵀθ̇ + σ̃ᵀσ̇)/Ξ.
// Hence θ̂˙ = +Ξ Proj(θ̂, P r̃ ρ) and σ̂˙ = +Ξ Proj(σ̂, P r̃) [4.27–4.28]: each bracket becomes
// θ̃ᵀ(Proj(θ̂, y) − y) ≤ 0 and V̇ ≤ −r̃ᵀ(Q + 2PZ) r̃ + O(1/Ξ). The spec's printed signs are thus
// consistent; the slip to avoid is the textbook −P r̃ (Hovakimyan & Cao's predictor carries
// +θ̂ᵀx + σ̂, ours −η̂), which turns both brackets positive and drives θ̂, σ̂ to their bounds.
// With η̂ = η the predictor reproduces the plant (r̃˙ = (Am − Z) r̃), and Γad = +C(s) η̂ [4.29]
// cancels the low-frequency part of η in ṙ = Am r + Γad − η.
// Am, Z, Q diagonal ⇒ P = diag(q_i / (−2 a_i)), and every joint is a scalar problem.
//
// ---- Discretisation (per joint, exact for the sampled-data loop) ---------------------------
// Over a sample [t_k, t_k + T) the effort, hence Γad, is held (the drive's zero-order hold), and
// the measured r and ρ are held at their sampled values. With e = r̂ − r, α = a − z,
// c = a r + Γad and κ = Ξ p (1 + ρ²) the predictor and both adaptation laws reduce to
//   ė = α e − (η̂ − c),   η̂˙ = κ e        (θ̂˙ = Ξ p ρ e, σ̂˙ = Ξ p e),
// a linear 2-state system with trace α < 0 and determinant κ > 0 (Hurwitz), solved exactly with
// e^{A T} (exp2x2). Its exact discretisation is stable for any Ξ and T: explicit Euler, by
// contrast, is unstable for |α| T > 2 (Z = 6e3, T = 1e-3) or Ξ p T² (1 + ρ²) ≳ 4. The increment
// of η̂ is split as the laws split it: Δθ̂ = ρ/(1+ρ²) Δη̂, Δσ̂ = Δη̂/(1+ρ²). Projection: the new
// (θ̂_i, σ̂_i) is clamped to the box |θ̂_i| ≤ θmax_i, |σ̂_i| ≤ σmax_i — the Euclidean projection onto
// a convex set that contains the true (θ, σ), so like Proj it never increases θ̃ᵀθ̃ + σ̃ᵀσ̃. On a
// sample where a clamp acts, r̂ is propagated instead with the clamped η̂ held, by the exact
// scalar solution r̂⁺ = e^{αT} r̂ + (e^{αT} − 1)/α · (z r + Γad − η̂). C(s) is driven with the
// mean of η̂ at both ends of the sample (SecondOrderLowPass: exact ZOH discretisation).
// (The alternative, the piecewise-constant law η̂(k) = Φ(T)⁻¹ e^{αT} r̃(k), Φ(T) = (e^{αT} − 1)/α
// — positive sign for our −η̂ predictor — estimates one lumped η̂ per sample and loses the θ̂/σ̂
// split and their bounds, so we keep the gradient laws of [4.27–4.28].)
//
// ---- ‖r_t‖_L∞ ------------------------------------------------------------------------------
// "norm" = 0 (default): the instantaneous ‖r(t)‖∞ = max_i |r_i(t)|. The bound η = θ‖r‖ + σ comes
// from a Lipschitz bound of the uncertainty in the state, and a manipulator's uncertainty at t
// (inertia and Coriolis mismatch, friction) depends on the current state, so the current norm is
// the informative regressor; the truncated sup is non-decreasing, so after the start-up
// transient (or one disturbance) it stays at its peak, θ̂ρ degenerates into a second constant
// bias, and it depends on when the law was started. "norm" = 1: the literal truncated norm,
// sup over [t_reset, t] of ‖r(τ)‖∞ (restarted by reset()).
//
// ---- Redundant robots ------------------------------------------------------------------------
// Efforts in the null space of Jmᵀ do not move the plant, so the measured r cannot correct a
// null-space component of η̂: if the predictor saw the raw Γad, any constant null-space η̂ with
// Γad = C(s) η̂ would be an equilibrium (1 − C(s) has a zero at s = 0), a marginally stable mode.
// When the base projects the output (Γ* = R Γ [4.48], "project_internal_forces"), the predictor
// therefore uses R Γad, the part the plant receives, and that mode decays. (On ARROW D.4 the
// difference is small: same tracking, σ̂ within ~25 %.)
//
// ---- Input gain (a tuning note) ------------------------------------------------------------
// The unit-gain reading puts (I − M⁻¹) Γ into η. With ideal estimation (η̂ = η) the loop
// Γad = C(s) η̂ then has, per joint of inertia m, the characteristic polynomial
// s² + 2ζωn s + ωn²/m: ωn_eff = ωn/√m and ζ_eff = ζ √m. On light rotary joints (VELOCE
// m ≈ 0.08 kg·m², 1/m ≈ 13) C(s) must stay slow (ωn = 12 works, ωn = 60 diverges on the test
// plant); on heavy linear axes (ARROW m ≈ 14–35 kg) the same C(s) makes Γad sluggish.
//
// ---- Hand-over -------------------------------------------------------------------------------
// The base class (controller.h) makes the first effort after hand_over() equal the applied one
// and lets the difference decay; the L1 states themselves start from reset values, and on the
// first step after reset() the predictor starts at r̂ = r (r̃ = 0).
#include "pkm/controllers/l1.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "pkm/controllers/parameter_estimate.h"

namespace pkm::controllers {

// ---- 2×2 exponential and the filter ----------------------------------------------------------

Eigen::Matrix2d exp2x2(const Eigen::Matrix2d& a, double t) noexcept {
  const double mu = 0.5 * (a(0, 0) + a(1, 1));
  const double det = a(0, 0) * a(1, 1) - a(0, 1) * a(1, 0);
  const double d2 = mu * mu - det;  // δ²
  double c = 0.0;                   // e^{μt} cosh(δt)   (or cos)
  double s = 0.0;                   // e^{μt} sinh(δt)/δ (or sin/ω)
  if (d2 > 0.0) {
    const double d = std::sqrt(d2);
    const double e_slow = std::exp((mu + d) * t);  // products formed in the exponent: no overflow
    const double e_fast = std::exp((mu - d) * t);
    c = 0.5 * (e_slow + e_fast);
    s = e_fast * std::expm1(2.0 * d * t) / (2.0 * d);  // → t e^{μt} as δ → 0, without cancelling
  } else if (d2 < 0.0) {
    const double w = std::sqrt(-d2);
    const double e = std::exp(mu * t);
    c = e * std::cos(w * t);
    s = e * std::sin(w * t) / w;
  } else {
    c = std::exp(mu * t);
    s = t * c;
  }
  Eigen::Matrix2d out = s * a;
  out(0, 0) += c - s * mu;
  out(1, 1) += c - s * mu;
  return out;
}

SecondOrderLowPass::SecondOrderLowPass(double wn, double zeta, int channels)
    : wn_(wn), zeta_(zeta) {
  y_ = JointVector::Zero(channels);
  y_dot_ = JointVector::Zero(channels);
}

void SecondOrderLowPass::reset() noexcept {
  y_.setZero();
  y_dot_.setZero();
}

void SecondOrderLowPass::discretise(double dt) noexcept {
  Eigen::Matrix2d a;
  a << 0.0, 1.0, -wn_ * wn_, -2.0 * zeta_ * wn_;
  ad_ = exp2x2(a, dt);
  // Bd = A⁻¹ (Ad − I) B with B = (0, ωn²) and A⁻¹ = [−2ζωn −1; ωn² 0] / ωn².
  const double v0 = ad_(0, 1), v1 = ad_(1, 1) - 1.0;
  bd_ << -2.0 * zeta_ * wn_ * v0 - v1, wn_ * wn_ * v0;
  dt_ = dt;
}

void SecondOrderLowPass::step(const JointVector& u, double dt) noexcept {
  if (dt != dt_) discretise(dt);
  for (int i = 0; i < y_.size(); ++i) {
    const double y = y_[i], yd = y_dot_[i];
    y_[i] = ad_(0, 0) * y + ad_(0, 1) * yd + bd_[0] * u[i];
    y_dot_[i] = ad_(1, 0) * y + ad_(1, 1) * yd + bd_[1] * u[i];
  }
}

void SecondOrderLowPass::set_state(const JointVector& y, const JointVector& y_dot) noexcept {
  if (y.size() != y_.size() || y_dot.size() != y_dot_.size()) return;
  y_ = y;
  y_dot_ = y_dot;
}

double SecondOrderLowPass::gain(double omega) const {
  const double re = wn_ * wn_ - omega * omega, im = 2.0 * zeta_ * wn_ * omega;
  return wn_ * wn_ / std::hypot(re, im);
}

double SecondOrderLowPass::phase(double omega) const {
  return -std::atan2(2.0 * zeta_ * wn_ * omega, wn_ * wn_ - omega * omega);
}

// ---- the laws ----------------------------------------------------------------------------------
namespace {

enum class Feedforward { kNone, kNominal, kAdaptive };

std::string format_value(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

/// Throws unless every entry of `v` satisfies `ok`, naming the law, parameter, joint and value.
template <typename Ok>
void require(const ParameterReader& reader, const char* name, const JointVector& v, Ok ok,
             const char* what) {
  const bool uniform = (v.array() == v[0]).all();  // one value given (or all equal)
  for (int i = 0; i < v.size(); ++i)
    if (!ok(v[i]))
      throw ParameterError("law " + reader.law() + ": parameter '" + name + "' must be " + what +
                           (uniform ? " (got " : " (joint " + std::to_string(i) + ": ") +
                           format_value(v[i]) + ")");
}

class L1 final : public Controller {
 public:
  L1(Feedforward ff, const robots::ParallelRobot& model, const ParameterReader& reader)
      : Controller(model, reader), ff_(ff), nominal_(model.nominal_parameters()) {
    const int n = model.num_actuators();
    lambda_ = reader.per_joint("lambda", n);
    am_ = reader.per_joint("am", n);
    z_ = reader.per_joint("z", n);
    const JointVector xi = JointVector::Constant(1, reader.scalar("xi"));
    theta_max_ = reader.per_joint("theta_max", n);
    sigma_max_ = reader.per_joint("sigma_max", n);
    const JointVector wn = JointVector::Constant(1, reader.scalar("filter_wn"));
    const JointVector zeta = JointVector::Constant(1, reader.scalar("filter_zeta"));
    const JointVector q = reader.per_joint("q", n, 1.0);
    const JointVector norm = JointVector::Constant(1, reader.scalar("norm", 0.0));
    // The base reads the same flag and applies R to the output; the predictor must see R Γad.
    project_ = model.is_redundant() &&
               reader.scalar("project_internal_forces", model.is_redundant() ? 1.0 : 0.0) != 0.0;

    const auto positive = [](double v) { return v > 0.0; };
    require(reader, "lambda", lambda_, positive, "> 0");
    require(
        reader, "am", am_, [](double v) { return v < 0.0; }, "< 0 (Am Hurwitz)");
    require(
        reader, "z", z_, [](double v) { return v >= 0.0; }, "≥ 0");
    require(reader, "xi", xi, positive, "> 0");
    require(reader, "theta_max", theta_max_, positive, "> 0");
    require(reader, "sigma_max", sigma_max_, positive, "> 0");
    require(reader, "filter_wn", wn, positive, "> 0 (rad/s)");
    require(reader, "filter_zeta", zeta, positive, "> 0");
    require(reader, "q", q, positive, "> 0");
    require(
        reader, "norm", norm, [](double v) { return v == 0.0 || v == 1.0; },
        "0 (instantaneous) or 1 (running sup)");

    xi_ = xi[0];
    running_sup_ = norm[0] == 1.0;
    p_ = q.cwiseQuotient(-2.0 * am_);  // Amᵀ P + P Am = −Q, diagonal
    filter_ = SecondOrderLowPass(wn[0], zeta[0], n);

    if (ff_ == Feedforward::kAdaptive) {
      estimate_.emplace(model, reader);
      for (auto& name : estimate_->diagnostic_names(model))
        estimate_diag_.push_back(add_diagnostic(name));
    }
    for (int i = 0; i < n; ++i) theta_diag_.push_back(add_diagnostic(indexed("theta_hat", i)));
    for (int i = 0; i < n; ++i) sigma_diag_.push_back(add_diagnostic(indexed("sigma_hat", i)));
    r_norm_diag_ = add_diagnostic("r_norm");

    r_hat_ = JointVector::Zero(n);
    theta_hat_ = JointVector::Zero(n);
    sigma_hat_ = JointVector::Zero(n);
    gad_ = JointVector::Zero(n);
    eta_in_ = JointVector::Zero(n);
    reset_state();
  }

  std::string_view law() const override {
    switch (ff_) {
      case Feedforward::kNone:
        return "l1";
      case Feedforward::kNominal:
        return "l1_nominal_ff";
      case Feedforward::kAdaptive:
        return "l1_adaptive_ff";
    }
    return "";
  }

 protected:
  void compute(const ControlInput& in, double dt, JointVector& effort) noexcept override {
    const auto& ref = *in.reference;
    const int n = num_actuators();
    // §4.6: r = (q̇ − q̇d) + Λ (q − qd), actual − desired.
    const JointVector r = (*in.q_dot - ref.q_dot) + lambda_.cwiseProduct(*in.q - ref.q);
    const double r_now = r.lpNorm<Eigen::Infinity>();
    rho_ = running_sup_ ? std::max(rho_, r_now) : r_now;  // ‖r_t‖_L∞ (see the header comment)
    if (!started_) {
      r_hat_ = r;  // predictor starts on the measurement: r̃(0) = 0
      started_ = true;
    }

    // Γad = C(s) η̂ [4.29]: the filter output, held over this sample (R Γad on redundant robots).
    gad_ = filter_.output();
    if (project_) project_internal_forces(model(), *in.measured, gad_);

    // §4.6 Γ = Am r + Γad; [4.30–4.36] + Γff; [4.37–4.46] + Yd Θ̂.
    effort = am_.cwiseProduct(r) + gad_;
    // Its PD part: Am r = −Am (ė + Λ e) with Am < 0 (e = desired − actual).
    set_drive_gains(-am_.cwiseProduct(lambda_), -am_);
    if (ff_ != Feedforward::kNone) {
      Regressor yd;
      model().regressor(*in.desired, ref.q_ddot, yd);  // Yd = Y(qd, q̇d, q̈d)
      if (ff_ == Feedforward::kNominal) {
        effort += yd * nominal_;  // = M(qd) q̈d + C(qd, q̇d) q̇d + G(qd), nominal Φ
      } else {
        effort += yd * estimate_->value();
        const ParameterVector psi = -(yd.transpose() * r);  // Θ̂˙ = −K Ydᵀ r (r = actual − desired)
        if (in.applied_as_computed) estimate_->update(psi, dt);
      }
    }

    // [4.26–4.28] predictor and projected adaptation over [t, t + dt), exact per joint.
    const double rho2 = rho_ * rho_;
    for (int i = 0; i < n; ++i) {
      const double a = am_[i], alpha = a - z_[i];
      const double eta0 = theta_hat_[i] * rho_ + sigma_hat_[i];
      const double c = a * r[i] + gad_[i];
      const double kappa = xi_ * p_[i] * (1.0 + rho2);
      Eigen::Matrix2d sys;
      sys << alpha, -1.0, kappa, 0.0;
      const Eigen::Matrix2d phi = exp2x2(sys, dt);
      const double e0 = r_hat_[i] - r[i], w0 = eta0 - c;
      const double e1 = phi(0, 0) * e0 + phi(0, 1) * w0;
      const double w1 = phi(1, 0) * e0 + phi(1, 1) * w0;
      const double d_eta = w1 - w0;
      // Frozen (the last effort was not applied as computed): the estimates are held and the
      // predictor propagates with them, as at a projection bound.
      const bool adapt = in.applied_as_computed;
      const double theta = adapt ? theta_hat_[i] + rho_ / (1.0 + rho2) * d_eta : theta_hat_[i];
      const double sigma = adapt ? sigma_hat_[i] + d_eta / (1.0 + rho2) : sigma_hat_[i];
      theta_hat_[i] = std::clamp(theta, -theta_max_[i], theta_max_[i]);
      sigma_hat_[i] = std::clamp(sigma, -sigma_max_[i], sigma_max_[i]);
      const double eta1 = theta_hat_[i] * rho_ + sigma_hat_[i];
      if (adapt && theta_hat_[i] == theta && sigma_hat_[i] == sigma) {
        r_hat_[i] = r[i] + e1;
      } else {  // at a bound: propagate the predictor with the projected estimate held
        const double decay = std::exp(alpha * dt);
        const double gain = std::expm1(alpha * dt) / alpha;
        r_hat_[i] = decay * r_hat_[i] + gain * (z_[i] * r[i] + gad_[i] - eta1);
      }
      eta_in_[i] = 0.5 * (eta0 + eta1);
    }
    filter_.step(eta_in_, dt);

    for (int i = 0; i < n; ++i) {
      set_diagnostic(theta_diag_[i], theta_hat_[i]);
      set_diagnostic(sigma_diag_[i], sigma_hat_[i]);
    }
    set_diagnostic(r_norm_diag_, rho_);
    if (estimate_) {
      int j = 0;
      for (int i = 0; i < estimate_->size(); ++i)
        if (estimate_->adapted(i)) set_diagnostic(estimate_diag_[j++], estimate_->value()[i]);
    }
  }

  void reset_state() noexcept override {
    started_ = false;
    rho_ = 0.0;
    r_hat_.setZero();
    theta_hat_.setZero();  // θ̂, σ̂ from 0 (thesis Table 7: "θ̂, σ̂ from 0")
    sigma_hat_.setZero();
    gad_.setZero();
    eta_in_.setZero();
    filter_.reset();
    if (estimate_) estimate_->reset();
  }

 private:
  static std::string indexed(const char* name, int i) {
    return std::string(name) + "[" + std::to_string(i) + "]";
  }

  Feedforward ff_;
  ParameterVector nominal_;
  JointVector lambda_, am_, z_, p_, theta_max_, sigma_max_;
  double xi_ = 0.0;
  bool running_sup_ = false;
  bool project_ = false;
  SecondOrderLowPass filter_;
  std::optional<ParameterEstimate> estimate_;

  bool started_ = false;
  double rho_ = 0.0;
  JointVector r_hat_, theta_hat_, sigma_hat_, gad_, eta_in_;

  std::vector<std::size_t> theta_diag_, sigma_diag_, estimate_diag_;
  std::size_t r_norm_diag_ = 0;
};

std::unique_ptr<Controller> make(Feedforward ff, const robots::ParallelRobot& model,
                                 const ParameterReader& reader) {
  auto law = std::make_unique<L1>(ff, model, reader);
  reader.finish();  // unknown parameter names are typos
  return law;
}

}  // namespace

std::unique_ptr<Controller> make_l1(const robots::ParallelRobot& model,
                                    const ParameterReader& reader) {
  return make(Feedforward::kNone, model, reader);
}
std::unique_ptr<Controller> make_l1_nominal_ff(const robots::ParallelRobot& model,
                                               const ParameterReader& reader) {
  return make(Feedforward::kNominal, model, reader);
}
std::unique_ptr<Controller> make_l1_adaptive_ff(const robots::ParallelRobot& model,
                                                const ParameterReader& reader) {
  return make(Feedforward::kAdaptive, model, reader);
}

}  // namespace pkm::controllers
