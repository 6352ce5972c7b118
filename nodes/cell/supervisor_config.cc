#include "supervisor_config.h"

#include <algorithm>
#include <cmath>

namespace pkm::cell {
namespace {

using supervisor::Action;
using supervisor::Check;

msg::StopCategory to_msg(pkm::config::StopCategory c) {
  switch (c) {
    case pkm::config::STOP_CAT0:
      return msg::STOP_CAT0;
    case pkm::config::STOP_CAT1:
      return msg::STOP_CAT1;
    case pkm::config::STOP_CAT2:
      return msg::STOP_CAT2;
    default:
      return msg::STOP_NONE;
  }
}

// One value for all actuators, or one each; `otherwise` when empty.
JointVector per_actuator(const google::protobuf::RepeatedField<double>& v, int n,
                         double otherwise) {
  if (v.empty()) return JointVector::Constant(n, otherwise);
  if (v.size() == 1) return JointVector::Constant(n, v[0]);
  JointVector out(n);
  for (int i = 0; i < n; ++i) out[i] = v[i];
  return out;
}

Action action(pkm::config::LimitAction a) {
  return a == pkm::config::TRIP ? Action::kTrip : Action::kSaturate;
}

}  // namespace

Reactions::Reactions(const pkm::config::SupervisorSpec& spec) {
  by_check_.fill(msg::STOP_CAT1);
  for (Check c : {Check::kNonFinite, Check::kWrongSize, Check::kGeometry, Check::kNoState,
                  Check::kWrongRobot})
    by_check_[static_cast<int>(c)] = msg::STOP_CAT0;
  for (Check c : {Check::kStaleSeq, Check::kOutOfOrderSeq, Check::kFutureSeq, Check::kNone})
    by_check_[static_cast<int>(c)] = msg::STOP_NONE;
  for (const auto& r : spec.reaction()) {
    if (r.check() == kControllerLost) {
      controller_lost_ = to_msg(r.stop());
      continue;
    }
    for (int c = 0; c < static_cast<int>(by_check_.size()); ++c)
      if (supervisor::to_string(static_cast<Check>(c)) == r.check())
        by_check_[c] = to_msg(r.stop());
  }
}

supervisor::Limits make_limits(const pkm::config::SupervisorSpec& spec,
                               const robots::ParallelRobot& robot) {
  using supervisor::kNoLimit;
  supervisor::Limits l = supervisor::default_limits(robot);
  const int n = robot.num_actuators();
  if (!spec.effort_max().empty()) l.effort_max = per_actuator(spec.effort_max(), n, kNoLimit);
  l.effort_action = action(spec.effort_action());
  if (!spec.effort_rate_max().empty())
    l.effort_rate_max = per_actuator(spec.effort_rate_max(), n, kNoLimit);
  l.effort_rate_action = action(spec.effort_rate_action());
  if (!spec.q_min().empty()) {
    l.q_min = per_actuator(spec.q_min(), n, -kNoLimit);
    l.q_max = per_actuator(spec.q_max(), n, kNoLimit);
  }
  if (!spec.q_dot_max().empty()) l.q_dot_max = per_actuator(spec.q_dot_max(), n, kNoLimit);
  if (spec.has_workspace()) {
    const auto& w = spec.workspace();
    if (w.cylinder_radius() > 0) {
      l.workspace.shape = supervisor::Workspace::Shape::kCylinder;
      l.workspace.cylinder_radius = w.cylinder_radius();
      l.workspace.cylinder_center_xy = {w.cylinder_center_xy(0), w.cylinder_center_xy(1)};
      l.workspace.z_min = w.z_min();
      l.workspace.z_max = w.z_max();
    } else {
      l.workspace.shape = supervisor::Workspace::Shape::kBox;
      l.workspace.box_min = {w.box_min(0), w.box_min(1), w.box_min(2)};
      l.workspace.box_max = {w.box_max(0), w.box_max(1), w.box_max(2)};
    }
  }
  if (spec.has_project_internal_forces())
    l.project_internal_forces = spec.project_internal_forces();
  if (spec.internal_force_norm_max() > 0)
    l.internal_force_norm_max = spec.internal_force_norm_max();
  if (spec.internal_force_component_max() > 0)
    l.internal_force_component_max = spec.internal_force_component_max();
  return l;
}

supervisor::StopConfig make_stop_config(const pkm::config::ControlledStopSpec& spec, int category,
                                        double dt) {
  supervisor::StopConfig c;
  c.category = category;
  if (spec.max_deceleration() > 0) c.max_deceleration = spec.max_deceleration();
  if (spec.max_jerk() > 0) c.max_jerk = spec.max_jerk();
  if (spec.max_angular_deceleration() > 0)
    c.max_angular_deceleration = spec.max_angular_deceleration();
  if (spec.max_angular_jerk() > 0) c.max_angular_jerk = spec.max_angular_jerk();
  if (spec.standstill_speed() > 0) c.standstill_speed = spec.standstill_speed();
  if (spec.standstill_cycles() > 0) c.standstill_cycles = spec.standstill_cycles();
  if (spec.standstill_window_s() > 0)  // the graph loader checked it fits the inline window
    c.standstill_cycles =
        std::max(2, static_cast<int>(std::lround(spec.standstill_window_s() / dt)));
  if (!spec.law().empty()) c.law = spec.law();
  return c;
}

msg::EventReason event_reason(Check check) {
  switch (check) {
    case Check::kWrongSize:
    case Check::kWrongRobot:
      return msg::REASON_WRONG_ROBOT;
    case Check::kNonFinite:
      return msg::REASON_NON_FINITE;
    case Check::kStaleSeq:
      return msg::REASON_STALE_SEQ;
    case Check::kOutOfOrderSeq:
    case Check::kFutureSeq:
      return msg::REASON_OUT_OF_ORDER_SEQ;
    case Check::kEffortLimit:
      return msg::REASON_EFFORT_LIMIT;
    case Check::kEffortRate:
      return msg::REASON_EFFORT_RATE_LIMIT;
    case Check::kJointPosition:
    case Check::kJointVelocity:
      return msg::REASON_JOINT_LIMIT;
    case Check::kWorkspace:
      return msg::REASON_WORKSPACE_LIMIT;
    case Check::kInternalForce:
    case Check::kInternalForceComponent:
      return msg::REASON_INTERNAL_FORCE;
    default:
      return msg::REASON_INTERNAL_ERROR;
  }
}

}  // namespace pkm::cell
