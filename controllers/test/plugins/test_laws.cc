// A control-law plugin for the tests, built as a project outside the tree would build one: a PD
// law, a law whose constructor throws, and a PD that goes wrong from a chosen time on (a plugin
// that misbehaves after a swap): returns NaN (nan_after_s), or never returns from its compute
// (hang_after_s).
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "pkm/controllers/plugin.h"

namespace {

using pkm::JointVector;
using pkm::controllers::ControlInput;
using pkm::controllers::Controller;
using pkm::controllers::ParameterReader;

class TestPd final : public Controller {
 public:
  TestPd(const pkm::robots::ParallelRobot& model, const ParameterReader& p)
      : Controller(model, p),
        kp_(p.per_joint("kp", model.num_actuators())),
        kd_(p.per_joint("kd", model.num_actuators())),
        nan_after_s_(p.scalar("nan_after_s", INFINITY)),
        hang_after_s_(p.scalar("hang_after_s", INFINITY)) {}
  std::string_view law() const override { return "test_pd"; }

 protected:
  void compute(const ControlInput& in, double, JointVector& effort) noexcept override {
    const auto& ref = *in.reference;
    effort = kp_.cwiseProduct(ref.q - *in.q) + kd_.cwiseProduct(ref.q_dot - *in.q_dot);
    if (in.time_s >= nan_after_s_) effort.setConstant(NAN);
    // Stuck for good. Sleeping, not spinning: to the supervisor a law that never answers is the
    // same either way, and a spinning one would only take a CPU from the other tests.
    while (in.time_s >= hang_after_s_) std::this_thread::sleep_for(std::chrono::seconds(1));
    set_drive_gains(kp_, kd_);
  }
  void reset_state() noexcept override {}

 private:
  JointVector kp_, kd_;
  double nan_after_s_, hang_after_s_;
};

std::unique_ptr<Controller> make_test_pd(const pkm::robots::ParallelRobot& model,
                                         const ParameterReader& p) {
  return std::make_unique<TestPd>(model, p);
}

std::unique_ptr<Controller> make_throwing(const pkm::robots::ParallelRobot&,
                                          const ParameterReader&) {
  throw std::runtime_error("no gains for this robot");
}

}  // namespace

PKM_CONTROLLER_PLUGIN("test_laws", {"test_pd", &make_test_pd}, {"throwing", &make_throwing})
