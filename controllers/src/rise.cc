// RISE (Xian et al.) [3.25–3.27], RISE with nominal feedforward [3.29] and adaptive RISE,
// thesis contribution 2 [3.29–3.31].
#include <cmath>
#include <optional>

#include "laws.h"
#include "pkm/controllers/parameter_estimate.h"

namespace pkm::controllers {
namespace {

enum class Feedforward { kNone, kNominal, kAdaptive };

class Rise final : public Controller {
 public:
  Rise(Feedforward ff, const robots::ParallelRobot& model, const ParameterReader& reader)
      : Controller(model, reader),
        ff_(ff),
        alpha1_(reader.per_joint("alpha1", model.num_actuators())),
        alpha2_(reader.per_joint("alpha2", model.num_actuators())),
        ks_(reader.per_joint("ks", model.num_actuators())),
        beta_(reader.per_joint("beta", model.num_actuators())),
        nominal_(model.nominal_parameters()) {
    if ((alpha1_.array() <= 0).any() || (alpha2_.array() <= 0).any() || (ks_.array() < 0).any() ||
        (beta_.array() < 0).any())
      throw ParameterError("law " + reader.law() + ": needs alpha1, alpha2 > 0 and ks, beta ≥ 0");
    if (ff_ == Feedforward::kAdaptive) {
      estimate_.emplace(model, reader);
      for (auto& name : estimate_->diagnostic_names(model))
        estimate_diag_.push_back(add_diagnostic(name));
    }
    e2_norm_ = add_diagnostic("e2_norm");
    reset_state();
  }

  std::string_view law() const override {
    switch (ff_) {
      case Feedforward::kNone:
        return "rise";
      case Feedforward::kNominal:
        return "rise_nominal_ff";
      case Feedforward::kAdaptive:
        return "adaptive_rise";
    }
    return "";
  }

 protected:
  void compute(const ControlInput& in, double dt, JointVector& effort) noexcept override {
    const auto& ref = *in.reference;
    const JointVector e1 = ref.q - *in.q;
    const JointVector e2 = ref.q_dot - *in.q_dot + alpha1_.cwiseProduct(e1);  // e2 = ė1 + α1 e1
    if (!started_) {  // t0: the effort starts from zero (RISE's −(ks+1) e2(t0) term)
      e2_at_t0_ = e2;
      integral_.setZero(e2.size());
      started_ = true;
    }
    const JointVector ks1 = ks_.array() + 1.0;
    // [3.27] Γ = (ks+1) e2 − (ks+1) e2(t0) + ∫ [(ks+1) α2 e2 + β sgn(e2)] dτ
    effort = ks1.cwiseProduct(e2 - e2_at_t0_) + integral_;
    set_drive_gains(ks1.cwiseProduct(alpha1_), ks1);  // (ks+1) e2 = (ks+1)(ė1 + α1 e1)
    for (int i = 0; i < e2.size() && in.applied_as_computed; ++i) {
      const double sgn = (e2[i] > 0) - (e2[i] < 0);
      integral_[i] += dt * (ks1[i] * alpha2_[i] * e2[i] + beta_[i] * sgn);
    }
    if (ff_ != Feedforward::kNone) {
      Regressor Yd;
      model().regressor(*in.desired, ref.q_ddot, Yd);
      if (ff_ == Feedforward::kNominal) {
        effort += Yd * nominal_;  // [3.29] with Φ̂ fixed at the nominal values
      } else {
        effort += Yd * estimate_->value();
        if (in.applied_as_computed)
          estimate_->update(Yd.transpose() * e2, dt);  // [3.30–3.31] ψ = Yd^T e2, projected
        int j = 0;
        for (int i = 0; i < estimate_->size(); ++i)
          if (estimate_->adapted(i)) set_diagnostic(estimate_diag_[j++], estimate_->value()[i]);
      }
    }
    set_diagnostic(e2_norm_, e2.norm());
  }
  void reset_state() noexcept override {
    started_ = false;
    if (estimate_) estimate_->reset();
  }

 private:
  Feedforward ff_;
  JointVector alpha1_, alpha2_, ks_, beta_;
  ParameterVector nominal_;
  std::optional<ParameterEstimate> estimate_;
  bool started_ = false;
  JointVector e2_at_t0_, integral_;
  std::vector<std::size_t> estimate_diag_;
  std::size_t e2_norm_ = 0;
};

}  // namespace

std::unique_ptr<Controller> make_rise(const robots::ParallelRobot& m, const ParameterReader& r) {
  return std::make_unique<Rise>(Feedforward::kNone, m, r);
}
std::unique_ptr<Controller> make_rise_nominal_ff(const robots::ParallelRobot& m,
                                                 const ParameterReader& r) {
  return std::make_unique<Rise>(Feedforward::kNominal, m, r);
}
std::unique_ptr<Controller> make_adaptive_rise(const robots::ParallelRobot& m,
                                               const ParameterReader& r) {
  return std::make_unique<Rise>(Feedforward::kAdaptive, m, r);
}

}  // namespace pkm::controllers
