// my_pd: a PD law with gravity compensation, Γ = Kp (qd − q) + Kd (q̇d − q̇) + G(q), as a plugin
// (pkm/controllers/plugin.h). Parameters: kp, kd (one value, or one per actuator).
#include <pkm/controllers/plugin.h>

namespace {

using pkm::JointMatrix;
using pkm::JointVector;
using pkm::controllers::ControlInput;
using pkm::controllers::Controller;
using pkm::controllers::ParameterReader;

class MyPd final : public Controller {
 public:
  MyPd(const pkm::robots::ParallelRobot& model, const ParameterReader& p)
      : Controller(model, p),
        kp_(p.per_joint("kp", model.num_actuators())),
        kd_(p.per_joint("kd", model.num_actuators())),
        phi_(model.nominal_parameters()) {}
  std::string_view law() const override { return "my_pd"; }

 protected:
  // Real time: no allocation (the matrices are of bounded size, on the stack), no lock.
  void compute(const ControlInput& in, double, JointVector& effort) noexcept override {
    const auto& ref = *in.reference;
    JointMatrix M, C;
    JointVector G;
    model().joint_space_model(*in.measured, phi_, M, C, G);
    effort = kp_.cwiseProduct(ref.q - *in.q) + kd_.cwiseProduct(ref.q_dot - *in.q_dot) + G;
    set_drive_gains(kp_, kd_);  // what the drives run over a lost command
  }
  void reset_state() noexcept override {}

 private:
  JointVector kp_, kd_;
  pkm::ParameterVector phi_;
};

std::unique_ptr<Controller> make_my_pd(const pkm::robots::ParallelRobot& model,
                                       const ParameterReader& parameters) {
  return std::make_unique<MyPd>(model, parameters);
}

}  // namespace

PKM_CONTROLLER_PLUGIN("my_pd", {"my_pd", &make_my_pd})
