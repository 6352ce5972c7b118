// pkmctl robots: the catalogue and the workspace check of every thesis trajectory.
#include <cstdio>
#include <string>
#include <string_view>

#include "commands.h"
#include "pkm/references/joint_reference.h"
#include "pkm/robots/catalogue.h"
#include "pkm/robots/robot_file.h"
#include "pkm/trajectory/builtin.h"

namespace pkmctl {
namespace {
using namespace pkm;
std::string json_escape(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

}  // namespace

int robots_command(bool json) {
  bool all_feasible = true;
  if (json) std::printf("{\"robots\": [");
  bool first_robot = true;
  for (auto name : robots::robot_names()) {
    const robots::ParallelRobot robot = robots::make_robot(name);
    const auto& d = robot.description();
    const JointVector limits = robot.effort_limits();
    const bool rotary = d.chains[0].kind == robots::ActuatorKind::kRotary;
    if (json) {
      std::printf(
          "%s{\"name\": \"%s\", \"actuators\": %d, \"dof\": %d, \"redundant\": %s, "
          "\"actuator_kind\": \"%s\", \"effort_limit\": %g, \"control_rate_hz\": %g, "
          "\"geometry\": \"%s\", \"parameters\": {",
          first_robot ? "" : ", ", d.name.c_str(), robot.num_actuators(), robot.num_dof(),
          robot.is_redundant() ? "true" : "false", rotary ? "rotary" : "linear", limits[0],
          d.control_rate_hz, json_escape(d.geometry_note).c_str());
      for (int p = 0; p < robot.num_parameters(); ++p)
        std::printf("%s\"%s\": %.6g", p ? ", " : "", d.parameter_names[p].c_str(),
                    d.nominal_parameters[p]);
      std::printf("}, \"trajectories\": [");
    } else {
      std::printf("%s: %d %s actuators (limit %g %s), %d DOF%s, control rate %g Hz\n",
                  d.name.c_str(), robot.num_actuators(), rotary ? "rotary" : "linear", limits[0],
                  rotary ? "N·m" : "N", robot.num_dof(), robot.is_redundant() ? " (redundant)" : "",
                  d.control_rate_hz);
      std::printf("  geometry: %s\n  Φ:", d.geometry_note.c_str());
      for (int p = 0; p < robot.num_parameters(); ++p)
        std::printf(" %s = %.5g", d.parameter_names[p].c_str(), d.nominal_parameters[p]);
      std::printf("\n");
    }
    first_robot = false;
    bool first_traj = true;
    for (const auto& t : references::thesis_trajectories()) {
      if (t.robot != name) continue;
      const auto trajectory = trajectory::make_builtin(t.trajectory);
      const auto phi = references::parameters_with_payload(robot, robot.nominal_parameters(),
                                                           t.payload_kg, t.payload_inertia_kgm2);
      const auto r = references::check_feasibility(robot, *trajectory, phi, d.control_rate_hz);
      all_feasible = all_feasible && r.feasible;
      if (json) {
        std::printf(
            "%s{\"trajectory\": \"%s\", \"payload_kg\": %g, \"feasible\": %s, "
            "\"samples\": %d, \"worst_condition_number\": %.4g, "
            "\"min_transmission\": %.4g, \"peak_effort_ratio\": %.4g, \"failure\": \"%s\"}",
            first_traj ? "" : ", ", t.trajectory, t.payload_kg, r.feasible ? "true" : "false",
            r.samples, r.worst_condition_number, r.min_transmission, r.peak_effort_ratio,
            json_escape(r.failure).c_str());
      } else {
        std::printf(
            "  workspace check %-22s payload %5.3f kg: %s — %d samples, worst κ %.2f, "
            "min transmission %.2f, peak effort %.1f %% of limit%s%s\n",
            t.trajectory, t.payload_kg, r.feasible ? "OK" : "FAILED", r.samples,
            r.worst_condition_number, r.min_transmission, 100.0 * r.peak_effort_ratio,
            r.feasible ? "" : ": ", r.failure.c_str());
      }
      first_traj = false;
    }
    if (json) std::printf("]}");
  }
  if (json) std::printf("], \"all_feasible\": %s}\n", all_feasible ? "true" : "false");
  return all_feasible ? 0 : 1;
}

int robot_check_command(std::string_view file, bool json) {
  const auto robot = robots::load_robot_file(std::string(file));  // refusals throw: exit 1
  const auto& d = robot.description;
  const auto r = robots::check_workspace(d);
  if (json) {
    std::printf(
        "{\"file\": \"%s\", \"name\": \"%s\", \"actuators\": %zu, \"dof\": %zu, \"ok\": true, "
        "\"poses_checked\": %d, \"worst_condition_number\": %.6g, \"min_transmission\": %.6g, "
        "\"max_round_trip\": %.3g, \"min_mass_eigenvalue\": %.6g}\n",
        json_escape(robot.origin).c_str(), d.name.c_str(), d.chains.size(), d.axes.size(), r.poses,
        r.worst_condition, r.min_transmission, r.max_round_trip, r.min_mass_eigenvalue);
    return 0;
  }
  std::printf("%s: robot '%s', %zu actuators, %zu DOF: ok\n", robot.origin.c_str(), d.name.c_str(),
              d.chains.size(), d.axes.size());
  std::printf(
      "  workspace: %d poses, worst κ %.3g (bound %g), min transmission %.3g (bound %g), "
      "FK∘IK within %.2g, smallest eigenvalue of M %.4g\n",
      r.poses, r.worst_condition, d.max_condition_number, r.min_transmission, d.min_transmission,
      r.max_round_trip, r.min_mass_eigenvalue);
  return 0;
}

int robot_export_command(std::string_view name) {
  std::fputs(robots::shipped_robot_text(name).c_str(), stdout);
  return 0;
}

}  // namespace pkmctl
