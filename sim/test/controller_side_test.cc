// The controller side's restart (torque off, a re-timed reference): after restart() the law's
// next effort is the one a freshly started law computes from the same measurement, whatever it
// integrated before (the re-entry after a stop starts from the measured state, not from windup).
#include <gtest/gtest.h>

#include "pkm/controllers/registry.h"
#include "pkm/controllers/starting_gains.h"
#include "pkm/robots/catalogue.h"
#include "pkm/sim/loop_parts.h"

namespace pkm::sim {
namespace {

ControllerSide make_side(const robots::ParallelRobot& model, const char* law) {
  return ControllerSide(
      controllers::make_controller(law, model, controllers::starting_gains(model, law)),
      1.0 / model.description().control_rate_hz);
}

TEST(ControllerSide, ARestartStartsTheLawFromItsInitialState) {
  const auto model = robots::make_robot("delta");
  for (const char* law : {"rise", "adaptive_rise", "dcal"}) {
    ControllerSide wound = make_side(model, law), fresh = make_side(model, law);
    // The platform held 10 mm below a reference it cannot follow (a stop): the integrators and
    // estimates of `wound` grow for a second.
    trajectory::CartesianSample setpoint{};
    PoseVector X = model.home_pose();
    X[2] -= 0.01;
    const JointVector q = model.inverse_geometry(X),
                      q_dot = JointVector::Zero(model.num_actuators());
    JointVector effort, wound_effort, fresh_effort;
    for (int k = 0; k < 1000; ++k)
      ASSERT_EQ(wound.step(k * 1e-3, q, q_dot, setpoint, {}, effort), robots::GeometryStatus::kOk);
    ASSERT_EQ(wound.step(1.0, q, q_dot, setpoint, {}, wound_effort), robots::GeometryStatus::kOk);
    ASSERT_EQ(fresh.step(1.0, q, q_dot, setpoint, {}, fresh_effort), robots::GeometryStatus::kOk);
    ASSERT_GT((wound_effort - fresh_effort).norm(), 1e-6) << law << ": nothing wound up";
    wound.restart();
    ASSERT_EQ(wound.step(1.0, q, q_dot, setpoint, {}, wound_effort), robots::GeometryStatus::kOk);
    EXPECT_LT((wound_effort - fresh_effort).norm(), 1e-9 * (1 + fresh_effort.norm())) << law;
  }
}

}  // namespace
}  // namespace pkm::sim
