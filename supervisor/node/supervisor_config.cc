#include "supervisor_config.h"

#include <algorithm>
#include <cmath>

#include "pkm/deploy/dds_config.h"
#include "pkm/runtime/participant.h"

namespace pkm::supervisor {
namespace {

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

// The graph's reactions over the defaults (Reactions()).
Reactions make_reactions(const pkm::config::SupervisorSpec& spec) {
  Reactions out;
  for (const auto& r : spec.reaction()) {
    if (r.check() == kControllerLost) {
      out.controller_lost = to_msg(r.stop());
      continue;
    }
    for (int c = 0; c < kCheckCount; ++c)
      if (to_string(static_cast<Check>(c)) == r.check()) out.by_check[c] = to_msg(r.stop());
  }
  return out;
}

Limits make_limits(const pkm::config::SupervisorSpec& spec, const robots::ParallelRobot& robot) {
  Limits l = default_limits(robot);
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
      l.workspace.shape = Workspace::Shape::kCylinder;
      l.workspace.cylinder_radius = w.cylinder_radius();
      l.workspace.cylinder_center_xy = {w.cylinder_center_xy(0), w.cylinder_center_xy(1)};
      l.workspace.z_min = w.z_min();
      l.workspace.z_max = w.z_max();
    } else {
      l.workspace.shape = Workspace::Shape::kBox;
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

StopConfig make_stop_config(const pkm::config::ControlledStopSpec& spec, int category, double dt) {
  StopConfig c;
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

}  // namespace

SupervisorConfig make_supervisor_config(const scenarios::Graph& graph,
                                        const robots::ParallelRobot& robot, std::uint64_t robot_id,
                                        std::int64_t samples, double dt) {
  const auto& spec = graph.spec().supervisor();
  SupervisorConfig c;
  c.limits = make_limits(spec, robot);
  c.stop1 = make_stop_config(spec.controlled_stop(), 1, dt);
  c.stop2 = make_stop_config(spec.controlled_stop(), 2, dt);
  c.reactions = make_reactions(spec);
  c.dt = dt;
  c.samples = samples;
  c.robot_id = robot_id;
  c.realtime = graph.realtime();
  c.deadline_cycles = graph.effort_deadline_cycles();
  c.late_effort_cycles = graph.late_effort_cycles();
  if (spec.controlled_stop().hold_drift_max_m() > 0)
    c.hold_drift_max_m = spec.controlled_stop().hold_drift_max_m();
  c.swap_handover_s = graph.swap_handover_s();
  if (spec.has_sustained_saturation_s()) c.sustained_saturation_s = spec.sustained_saturation_s();
  if (spec.resume().has_lead_s()) c.resume_lead_s = spec.resume().lead_s();
  if (spec.resume().has_reentry_s()) c.reentry_s = spec.resume().reentry_s();
  for (const auto& n : graph.nodes_of(pkm::config::CONTROLLER)) {
    c.controllers.push_back(n.controller_id);
    // DDS Security: the id answers for its node's identity only. Its certificate must be on the
    // supervisor's host too (public; fails closed when missing).
    if (const auto dir = deploy::dds_config(graph, n).security_dir; !dir.empty())
      c.controller_keys.push_back(
          runtime::identity_participant_key(runtime::SecurityFiles::in(dir, n.name).certificate,
                                            "controller '" + n.controller_id + "': "));
  }
  c.active = graph.active_controller();
  c.failover.assign(graph.spec().supervisor().failover().begin(),
                    graph.spec().supervisor().failover().end());
  c.failover_after_cycles = graph.failover_after_cycles();
  if (spec.has_standby_wait_s()) c.standby_wait_s = spec.standby_wait_s();
  c.torque_pd = graph.scenario().sensors_and_drives().torque_pd;  // what the drives take
  c.reference_horizon_s = graph.scenario().sensors_and_drives().reference_horizon_s;
  return c;
}

}  // namespace pkm::supervisor
