// pkmctl sim: runs a scenario (or one law on one robot) through the in-process closed loop.
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>

#include "commands.h"
#include "pkm/config/text_proto.h"
#include "pkm/controllers/registry.h"
#include "pkm/controllers/starting_gains.h"
#include "pkm/references/joint_reference.h"
#include "pkm/robots/catalogue.h"
#include "pkm/scenarios/scenario.h"
#include "pkm/trajectory/builtin.h"

namespace pkmctl {
namespace {

using namespace pkm;

int list() {
  std::printf("scenarios:\n");
  for (const auto& f : scenarios::shipped_scenarios()) {
    try {
      const auto s = scenarios::Scenario::load(f);
      std::printf("  %-44s experiment %d, %s: %s\n", f.string().c_str(), s.spec().experiment(),
                  s.robot_name().c_str(), s.spec().description().c_str());
    } catch (const std::exception& e) {
      std::printf("  %-44s INVALID: %s\n", f.string().c_str(), e.what());
    }
  }
  std::printf("robots:");
  for (auto r : robots::robot_names()) std::printf(" %s", std::string(r).c_str());
  std::printf("\ntrajectories:");
  for (auto t : trajectory::builtin_names()) std::printf(" %s", std::string(t).c_str());
  std::printf("\nlaws:");
  for (auto l : controllers::law_names()) std::printf(" %s", std::string(l).c_str());
  std::printf("\n");
  return 0;
}

struct SimOptions {
  bool json = false, markdown = false, list = false;
  std::vector<std::string> files, params;
  std::string csv_dir, robot, law, traj, duration, command_loss, plugin;
};

SimOptions parse_sim_options(const std::vector<std::string_view>& args) {
  SimOptions o;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string a(args[i]);
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw config::ConfigError("option " + a + " needs a value");
      return std::string(args[++i]);
    };
    if (a == "--list")
      o.list = true;
    else if (a == "--json")
      o.json = true;
    else if (a == "--markdown")
      o.markdown = true;
    else if (a == "--command-loss")
      o.command_loss = value();
    else if (a == "--csv")
      o.csv_dir = value();
    else if (a == "--robot")
      o.robot = value();
    else if (a == "--law")
      o.law = value();
    else if (a == "--plugin")
      o.plugin = value();
    else if (a == "--trajectory")
      o.traj = value();
    else if (a == "--duration")
      o.duration = value();
    else if (a == "--param")
      o.params.push_back(value());
    else if (!a.empty() && a[0] != '-')
      o.files.push_back(a);
    else
      throw config::ConfigError("unexpected argument '" + a + "' (see pkmctl sim --help)");
  }
  return o;
}

// The experiments table of every file given (or every shipped scenario); with --command-loss,
// the lost-commands table: each run with and without, judged against issue 11's 1.5× bound.
int markdown_tables(SimOptions o) {
  if (o.files.empty())
    for (const auto& f : scenarios::shipped_scenarios()) o.files.push_back(f.string());
  if (o.command_loss.empty()) {
    std::fputs(scenarios::markdown_header().c_str(), stdout);
    for (const auto& f : o.files) {
      const auto s = scenarios::Scenario::load(f);
      std::fputs(scenarios::to_markdown_row(s.run(), s.spec().description()).c_str(), stdout);
      std::fflush(stdout);
    }
    return 0;
  }
  constexpr double kBound = 1.5;
  std::fputs(scenarios::loss_table_header(o.command_loss, kBound).c_str(), stdout);
  bool all_ok = true;
  for (const auto& f : o.files) {
    const auto s = scenarios::Scenario::load(f);
    const auto lossy = s.with_command_loss("--command-loss", o.command_loss);
    const auto a = s.run(), b = lossy.run();
    std::fputs(scenarios::to_loss_table_rows(lossy, a, b, kBound).c_str(), stdout);
    std::fflush(stdout);
    for (std::size_t i = 0; i < b.controllers.size(); ++i)
      all_ok = all_ok && !b.controllers[i].run.plant_fault &&
               b.controllers[i].run.rmse_translation_mm <=
                   kBound * a.controllers[i].run.rmse_translation_mm;
  }
  return all_ok ? 0 : 1;
}

// --robot NAME|FILE: a shipped robot's name (the catalogue refuses an unknown one, naming the
// valid ones), or one's own robot file (a path: it has a '/' or ends in .pbtxt), loaded and
// checked.
robots::ParallelRobot robot_of(const std::string& robot, bool is_file) {
  if (is_file) return robots::ParallelRobot(robots::load_robot_file(robot).description);
  return robots::make_robot(robot);
}

// --robot R --law L [--trajectory T] [--duration S] [--param NAME=V,…]: a scenario composed as
// text, so that it goes through the one loader and its checks; without --param, the law's
// tested starting gains on that robot.
scenarios::Scenario composed_scenario(const SimOptions& o) {
  if (o.robot.empty() || o.law.empty())
    throw config::ConfigError(
        "expected a scenario FILE, or --robot R --law L (see pkmctl sim --help)");
  const bool is_file = o.robot.find('/') != std::string::npos ||
                       (o.robot.size() > 6 && o.robot.substr(o.robot.size() - 6) == ".pbtxt");
  const robots::ParallelRobot model = robot_of(o.robot, is_file);
  const char* thesis = references::thesis_trajectory_for(model.name());
  if (o.traj.empty() && !thesis)
    throw config::ConfigError("--trajectory: the thesis ran no trajectory on '" + model.name() +
                              "'; name one (pkmctl sim --list)");
  std::ostringstream text;
  text << "name: \"" << model.name() << "_" << o.law << "\"\n"
       << (is_file ? "robot_file: \"" + std::filesystem::absolute(o.robot).string()
                   : "robot: \"" + o.robot)
       << "\"\ntrajectory { builtin: \"" << (o.traj.empty() ? std::string(thesis) : o.traj) << "\" "
       << (o.duration.empty() ? "" : "duration_s: " + o.duration) << " }\n"
       << "controller { law: \"" << o.law << "\"\n";
  if (!o.plugin.empty()) text << "  plugin: \"" << o.plugin << "\"\n";
  std::vector<std::string> params = o.params;
  if (!o.plugin.empty() && params.empty())
    throw config::ConfigError(
        "--plugin: a plugin's law has no starting gains here; give them "
        "with --param NAME=V[,V…]");
  const controllers::ParameterSet starting =
      o.plugin.empty() ? controllers::starting_gains(model, o.law) : controllers::ParameterSet{};
  if (params.empty())
    for (const auto& [name, values] : starting.values()) {
      std::string joined;
      for (double v : values) joined += (joined.empty() ? "" : ",") + std::to_string(v);
      params.push_back(name + "=" + joined);
    }
  for (const auto& p : params) {
    const auto eq = p.find('=');
    if (eq == std::string::npos)
      throw config::ConfigError("--param expects NAME=V[,V…], got '" + p + "'");
    text << "  parameter { name: \"" << p.substr(0, eq) << "\" value: [" << p.substr(eq + 1)
         << "] }\n";
  }
  text << "}\n";
  return scenarios::Scenario::parse("<command line>", text.str());
}

}  // namespace

int sim_command(const std::vector<std::string_view>& args) {
  const auto o = parse_sim_options(args);
  if (o.list) return list();
  if (o.markdown) return markdown_tables(o);
  if (o.files.size() > 1)
    throw config::ConfigError("expected one scenario FILE (or --markdown FILES…)");
  const auto scenario =
      o.files.empty() ? composed_scenario(o) : scenarios::Scenario::load(o.files[0]);
  const auto result = scenario.run(o.csv_dir);
  if (o.json)
    std::printf("%s\n", scenarios::to_json(result).c_str());
  else
    std::fputs(scenarios::to_table(result).c_str(), stdout);
  for (const auto& c : result.controllers)
    if (c.run.plant_fault) return 1;
  return 0;
}

}  // namespace pkmctl
