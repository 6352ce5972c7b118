// pkmctl robots: the catalogue and the workspace check of every thesis trajectory.
#include <cstdio>
#include <string>
#include <string_view>

#include "commands.h"
#include "pkm/references/joint_reference.h"
#include "pkm/robots/catalogue.h"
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

}  // namespace pkmctl
