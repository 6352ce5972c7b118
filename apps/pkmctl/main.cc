// pkmctl — the project's one command-line tool. Subcommands grow with the product; today:
//   pkmctl robots [--json]   the robot catalogue and the workspace check of every thesis trajectory
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "pkm/references/joint_reference.h"
#include "pkm/robots/catalogue.h"
#include "pkm/trajectory/builtin.h"

namespace {

using namespace pkm;

constexpr const char* kUsage =
    "usage: pkmctl <command> [options]\n"
    "\n"
    "commands:\n"
    "  robots [--json]   list the robots (DOF, actuators, parameters, chosen geometry) and check\n"
    "                    every thesis trajectory on its robot (reach, conditioning, efforts)\n"
    "  help              this text\n";

std::string json_escape(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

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

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string_view> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "help" || args[0] == "--help" || args[0] == "-h") {
    std::fputs(kUsage, args.empty() ? stderr : stdout);
    return args.empty() ? 2 : 0;
  }
  try {
    if (args[0] == "robots") {
      bool json = false;
      for (std::size_t i = 1; i < args.size(); ++i) {
        if (args[i] == "--json") {
          json = true;
        } else {
          std::fprintf(stderr, "pkmctl robots: unknown option '%s' (expected --json)\n",
                       std::string(args[i]).c_str());
          return 2;
        }
      }
      return robots_command(json);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pkmctl %s: %s\n", std::string(args[0]).c_str(), e.what());
    return 1;
  }
  std::fprintf(stderr, "pkmctl: unknown command '%s'\n\n%s", std::string(args[0]).c_str(), kUsage);
  return 2;
}
