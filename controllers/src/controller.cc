#include "pkm/controllers/controller.h"

#include <cmath>

#include "pkm/controllers/parameter_estimate.h"

namespace pkm::controllers {
namespace {
bool sized_and_finite(const JointVector* v, int n) {
  return v && v->size() == n && v->allFinite();
}
bool kinematics_ok(const robots::Kinematics* k, int n) {
  return k && k->q.size() == n && k->Jm.rows() == n && k->X.allFinite() && k->X_dot.allFinite() &&
         k->Jm.allFinite() && k->Jm_dot.allFinite();
}
}  // namespace

Controller::Controller(const robots::ParallelRobot& model, const ParameterReader& reader)
    : model_(model), n_(model.num_actuators()) {
  project_ = reader.scalar("project_internal_forces", model.is_redundant() ? 1.0 : 0.0) != 0.0;
  const double handover_time_s = reader.scalar("handover_time_s", 0.05);
  if (!(handover_time_s > 0))
    throw ParameterError("law " + reader.law() + ": 'handover_time_s' must be > 0");
  handover_ = HandOver(n_, handover_time_s);
  drive_kp_ = drive_kd_ = JointVector::Zero(n_);
}

StepResult Controller::step(const ControlInput& in, double dt, JointVector& effort) noexcept {
  effort.setZero(n_);
  drive_kp_.setZero();
  drive_kd_.setZero();
  const auto* ref = in.reference;
  if (!sized_and_finite(in.q, n_) || !sized_and_finite(in.q_dot, n_) || !ref ||
      !sized_and_finite(&ref->q, n_) || !sized_and_finite(&ref->q_dot, n_) ||
      !sized_and_finite(&ref->q_ddot, n_) || !kinematics_ok(in.measured, n_) ||
      !kinematics_ok(in.desired, n_) || !(dt > 0) || !std::isfinite(in.time_s))
    return StepResult::kInvalidInput;
  compute(in, dt, effort);
  if (project_) project_internal_forces(model_, *in.measured, effort);
  handover_.apply(dt, effort);
  return StepResult::kOk;
}

void Controller::hand_over(const JointVector& applied_effort) noexcept {
  handover_.start(applied_effort);
}

void Controller::reset() noexcept {
  handover_.reset();
  reset_state();
}

}  // namespace pkm::controllers
