// Desired compensation adaptive law (Sadegh & Horowitz) [3.3–3.4] and its nonlinear-gain
// variant, thesis contribution 1 [3.11–3.13].
#include <cmath>

#include "laws.h"
#include "pkm/controllers/parameter_estimate.h"

namespace pkm::controllers {
namespace {

class Dcal final : public Controller {
 public:
  Dcal(bool nonlinear, const robots::ParallelRobot& model, const ParameterReader& reader)
      : Controller(model, reader),
        nonlinear_(nonlinear),
        lambda_(reader.per_joint("lambda", model.num_actuators())),
        kp_(reader.per_joint("kp", model.num_actuators())),
        kv_(reader.per_joint("kv", model.num_actuators())),
        sigma_(reader.scalar("sigma", 0.0)),
        estimate_(model, reader) {
    const int n = model.num_actuators();
    if (nonlinear_) {
      alpha_p_ = reader.per_joint("alpha_p", n);
      alpha_v_ = reader.per_joint("alpha_v", n);
      delta_p_ = reader.per_joint("delta_p", n);
      delta_v_ = reader.per_joint("delta_v", n);
      if ((delta_p_.array() <= 0).any() || (delta_v_.array() <= 0).any())
        throw ParameterError("law " + reader.law() + ": 'delta_p' and 'delta_v' must be > 0");
      if ((alpha_p_.array() < 1).any() || (alpha_v_.array() < 1).any())
        throw ParameterError("law " + reader.law() + ": 'alpha_p' and 'alpha_v' must be ≥ 1");
    }
    if ((lambda_.array() <= 0).any() || (kp_.array() < 0).any() || (kv_.array() <= 0).any() ||
        sigma_ < 0)
      throw ParameterError("law " + reader.law() + ": needs lambda > 0, kp ≥ 0, kv > 0, sigma ≥ 0");
    for (auto& name : estimate_.diagnostic_names(model))
      estimate_diag_.push_back(add_diagnostic(name));
    ev_norm_ = add_diagnostic("ev_norm");
  }

  std::string_view law() const override { return nonlinear_ ? "nonlinear_gain_dcal" : "dcal"; }

 protected:
  void compute(const ControlInput& in, double dt, JointVector& effort) noexcept override {
    const auto& ref = *in.reference;
    const JointVector e = ref.q - *in.q;
    const JointVector ev = ref.q_dot - *in.q_dot + lambda_.cwiseProduct(e);  // [3.3] ev = ė + λe
    Regressor Yd;
    model().regressor(*in.desired, ref.q_ddot, Yd);  // Yd = Y(qd, q̇d, q̈d)
    JointVector kp = kp_, kv = kv_;
    if (nonlinear_) {  // Han's function [3.12–3.13]: the gain grows with the error beyond δ
      for (int i = 0; i < e.size(); ++i) {
        kp[i] = kp_[i] * std::pow(std::max(std::abs(e[i]), delta_p_[i]), alpha_p_[i] - 1.0);
        kv[i] = kv_[i] * std::pow(std::max(std::abs(ev[i]), delta_v_[i]), alpha_v_[i] - 1.0);
      }
    }
    // [3.4] Γ = Yd Φ̂ + Kp e + Kv ev + σ‖e‖² ev
    effort = Yd * estimate_.value() + kp.cwiseProduct(e) + kv.cwiseProduct(ev) +
             sigma_ * e.squaredNorm() * ev;
    // Its PD part: ev = ė + λe, so Kp e + K ev = (Kp + K λ) e + K ė with K = Kv + σ‖e‖².
    const JointVector kd = kv.array() + sigma_ * e.squaredNorm();
    set_drive_gains(kp + kd.cwiseProduct(lambda_), kd);
    if (in.applied_as_computed) estimate_.update(Yd.transpose() * ev, dt);  // Φ̂˙ = K Yd^T ev
    int j = 0;
    for (int i = 0; i < estimate_.size(); ++i)
      if (estimate_.adapted(i)) set_diagnostic(estimate_diag_[j++], estimate_.value()[i]);
    set_diagnostic(ev_norm_, ev.norm());
  }
  void reset_state() noexcept override { estimate_.reset(); }

 private:
  bool nonlinear_;
  JointVector lambda_, kp_, kv_, alpha_p_, alpha_v_, delta_p_, delta_v_;
  double sigma_;
  ParameterEstimate estimate_;
  std::vector<std::size_t> estimate_diag_;
  std::size_t ev_norm_ = 0;
};

}  // namespace

std::unique_ptr<Controller> make_dcal(const robots::ParallelRobot& m, const ParameterReader& r) {
  return std::make_unique<Dcal>(false, m, r);
}
std::unique_ptr<Controller> make_nonlinear_gain_dcal(const robots::ParallelRobot& m,
                                                     const ParameterReader& r) {
  return std::make_unique<Dcal>(true, m, r);
}

}  // namespace pkm::controllers
