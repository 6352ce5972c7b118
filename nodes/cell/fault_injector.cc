#include "fault_injector.h"

#include <algorithm>
#include <cmath>

namespace pkm::cell {

using Kind = pkm::config::FaultInjection;

FaultInjector::FaultInjector(const pkm::config::FaultInjection& fault,
                             const robots::ParallelRobot& model)
    : fault_(fault),
      model_(model),
      limits_(model.effort_limits()),
      projector_(JointMatrix::Zero(model.num_actuators(), model.num_actuators())) {}

bool FaultInjector::applies_at(long long k) const noexcept {
  const long long cycles = fault_.cycles() > 0 ? fault_.cycles() : 1;
  const long long every = fault_.every() > 0 ? fault_.every() : 1;
  const long long from = fault_.at_cycle();
  return fault_.kind() != Kind::NONE && k >= from && k < from + cycles * every &&
         (k - from) % every == 0;
}

bool FaultInjector::corrupts_state(long long k) const noexcept {
  return fault_.kind() == Kind::CORRUPT_STATE && applies_at(k);
}

bool FaultInjector::crashes_at(long long k) const noexcept {
  return fault_.kind() == Kind::CRASH && k == fault_.at_cycle();
}

bool FaultInjector::throws_at(long long k) const noexcept {
  return fault_.kind() == Kind::THROW && k == fault_.at_cycle();
}

double FaultInjector::stall_s_at(long long k) const noexcept {
  return fault_.kind() == Kind::STALL && k == fault_.at_cycle() ? std::max(0.0, fault_.value())
                                                                : 0.0;
}

bool FaultInjector::alter(long long k, const robots::Kinematics& measured,
                          msg::Effort& e) noexcept {
  if (!applies_at(k)) return false;
  const int n = model_.num_actuators();
  const double value = fault_.value();
  switch (fault_.kind()) {
    case Kind::EFFORT_SCALE:
      for (int i = 0; i < n; ++i) e.tau()[i] = value * limits_[i] * (e.tau()[i] < 0 ? -1.0 : 1.0);
      return true;
    case Kind::NAN_EFFORT:
      e.tau()[0] = std::nan("");
      return true;
    case Kind::OLD_SEQ:
      e.seq(e.seq() - static_cast<std::uint64_t>(std::max(1.0, value)));
      return true;
    case Kind::FUTURE_SEQ:
      e.seq(e.seq() + static_cast<std::uint64_t>(std::max(1.0, value)));
      return true;
    case Kind::WRONG_ROBOT:
      if (value > 0)
        e.actuator_count(static_cast<std::uint16_t>(value));
      else
        e.robot_id(e.robot_id() ^ 1);
      return true;
    case Kind::INTERNAL_FORCE: {
      // A pure internal force: (I − R)u moves nothing (JmᵀΓint = 0) but loads the mechanism.
      model_.internal_force_projector(measured, projector_);
      JointVector u = JointVector::Ones(n);
      u(0) = -1.0;
      const JointVector internal = u - projector_ * u;
      const double norm = internal.norm();
      if (norm > 1e-9)  // (none on a non-redundant robot)
        for (int i = 0; i < n; ++i) e.tau()[i] += value * internal[i] / norm;
      return true;
    }
    default:  // NONE; CORRUPT_STATE acts on the measurement (corrupts_state), not the effort
      return false;
  }
}

}  // namespace pkm::cell
