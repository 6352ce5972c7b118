// The non-adaptive baselines of spec §4.1 (thesis ch. 2). Errors e = qd − q, ė = q̇d − q̇.
#include "laws.h"

namespace pkm::controllers {
namespace {

enum class Baseline { kPd, kPdGravity, kPdFeedforward, kAugmentedPd, kComputedTorque };

class BaselineLaw final : public Controller {
 public:
  BaselineLaw(Baseline kind, const robots::ParallelRobot& model, const ParameterReader& reader)
      : Controller(model, reader),
        kind_(kind),
        kp_(reader.per_joint("kp", model.num_actuators())),
        kd_(reader.per_joint("kd", model.num_actuators())),
        phi_(model.nominal_parameters()) {
    if ((kp_.array() < 0).any() || (kd_.array() < 0).any())
      throw ParameterError("law " + reader.law() + ": 'kp' and 'kd' must be ≥ 0");
    e_norm_ = add_diagnostic("e_norm");
  }

  std::string_view law() const override {
    switch (kind_) {
      case Baseline::kPd:
        return "pd";
      case Baseline::kPdGravity:
        return "pd_gravity";
      case Baseline::kPdFeedforward:
        return "pd_feedforward";
      case Baseline::kAugmentedPd:
        return "augmented_pd";
      case Baseline::kComputedTorque:
        return "computed_torque";
    }
    return "";
  }

 protected:
  void compute(const ControlInput& in, double, JointVector& effort) noexcept override {
    const auto& ref = *in.reference;
    const JointVector e = ref.q - *in.q, e_dot = ref.q_dot - *in.q_dot;
    set_diagnostic(e_norm_, e.norm());
    JointMatrix M, C;
    JointVector G;
    switch (kind_) {
      case Baseline::kPd:  // Γ = Kp e + Kd ė
        effort = kp_.cwiseProduct(e) + kd_.cwiseProduct(e_dot);
        break;
      case Baseline::kPdGravity:  // [2.12] + G(q)
        model().joint_space_model(*in.measured, phi_, M, C, G);
        effort = kp_.cwiseProduct(e) + kd_.cwiseProduct(e_dot) + G;
        break;
      case Baseline::kPdFeedforward:  // [2.13] + M(qd)q̈d + C(qd,q̇d)q̇d + G(qd)
        model().inverse_dynamics(*in.desired, ref.q_ddot, phi_, G);
        effort = kp_.cwiseProduct(e) + kd_.cwiseProduct(e_dot) + G;
        break;
      case Baseline::kAugmentedPd:  // [2.14] + M(q)q̈d + C(q,q̇)q̇d + G(q)
        model().joint_space_model(*in.measured, phi_, M, C, G);
        effort = kp_.cwiseProduct(e) + kd_.cwiseProduct(e_dot) + M * ref.q_ddot + C * ref.q_dot + G;
        break;
      case Baseline::kComputedTorque:  // [2.15] M(q)[q̈d + Kp e + Kd ė] + C(q,q̇)q̇ + G(q)
        model().joint_space_model(*in.measured, phi_, M, C, G);
        effort =
            M * (ref.q_ddot + kp_.cwiseProduct(e) + kd_.cwiseProduct(e_dot)) + C * *in.q_dot + G;
        // The drives get the diagonal of M Kp, M Kd (each actuator's own inertia).
        set_drive_gains(M.diagonal().cwiseProduct(kp_), M.diagonal().cwiseProduct(kd_));
        return;
    }
    set_drive_gains(kp_, kd_);
  }
  void reset_state() noexcept override {}

 private:
  Baseline kind_;
  JointVector kp_, kd_;
  ParameterVector phi_;  // the model's nominal Φ
  std::size_t e_norm_ = 0;
};

}  // namespace

#define PKM_BASELINE_FACTORY(fn, kind)                                                       \
  std::unique_ptr<Controller> fn(const robots::ParallelRobot& m, const ParameterReader& r) { \
    return std::make_unique<BaselineLaw>(Baseline::kind, m, r);                              \
  }
PKM_BASELINE_FACTORY(make_pd, kPd)
PKM_BASELINE_FACTORY(make_pd_gravity, kPdGravity)
PKM_BASELINE_FACTORY(make_pd_feedforward, kPdFeedforward)
PKM_BASELINE_FACTORY(make_augmented_pd, kAugmentedPd)
PKM_BASELINE_FACTORY(make_computed_torque, kComputedTorque)
#undef PKM_BASELINE_FACTORY

}  // namespace pkm::controllers
