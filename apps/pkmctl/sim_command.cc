// pkmctl sim: runs a scenario (or one law on one robot) through the in-process closed loop.
#include <cstdio>
#include <sstream>
#include <string>

#include "commands.h"
#include "pkm/controllers/registry.h"
#include "pkm/controllers/starting_gains.h"
#include "pkm/references/joint_reference.h"
#include "pkm/robots/catalogue.h"
#include "pkm/scenarios/scenario.h"
#include "pkm/scenarios/text_proto.h"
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
                  s.spec().robot().c_str(), s.spec().description().c_str());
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

}  // namespace

int sim_command(const std::vector<std::string_view>& args) {
  bool json = false, markdown = false;
  std::vector<std::string> files;
  std::string file, csv_dir, robot, law, traj, duration, command_loss;
  std::vector<std::string> params;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string a(args[i]);
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw scenarios::ConfigError("option " + a + " needs a value");
      return std::string(args[++i]);
    };
    if (a == "--list") return list();
    if (a == "--json")
      json = true;
    else if (a == "--markdown")
      markdown = true;
    else if (a == "--command-loss")
      command_loss = value();
    else if (a == "--csv")
      csv_dir = value();
    else if (a == "--robot")
      robot = value();
    else if (a == "--law")
      law = value();
    else if (a == "--trajectory")
      traj = value();
    else if (a == "--duration")
      duration = value();
    else if (a == "--param")
      params.push_back(value());
    else if (!a.empty() && a[0] != '-')
      files.push_back(a);
    else
      throw scenarios::ConfigError("unexpected argument '" + a + "' (see pkmctl sim --help)");
  }
  if (markdown) {  // the experiments table: every file given, or every shipped scenario
    if (files.empty())
      for (const auto& f : scenarios::shipped_scenarios()) files.push_back(f.string());
    if (!command_loss.empty()) {      // the lost-commands table: each run with and without
      constexpr double kBound = 1.5;  // issue 11's acceptance: within 1.5× of lossless
      std::fputs(scenarios::loss_table_header(command_loss, kBound).c_str(), stdout);
      bool all_ok = true;
      for (const auto& f : files) {
        const auto s = scenarios::Scenario::load(f);
        const auto lossy = s.with_command_loss("--command-loss", command_loss);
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
    std::fputs(scenarios::markdown_header().c_str(), stdout);
    for (const auto& f : files) {
      const auto s = scenarios::Scenario::load(f);
      std::fputs(scenarios::to_markdown_row(s.run(), s.spec().description()).c_str(), stdout);
      std::fflush(stdout);
    }
    return 0;
  }
  if (files.size() > 1)
    throw scenarios::ConfigError("expected one scenario FILE (or --markdown FILES…)");
  if (!files.empty()) file = files[0];
  scenarios::Scenario scenario = [&] {
    if (!file.empty()) return scenarios::Scenario::load(file);
    if (robot.empty() || law.empty())
      throw scenarios::ConfigError(
          "expected a scenario FILE, or --robot R --law L (see pkmctl sim --help)");
    // Compose the scenario as text so it goes through the one loader and its checks.
    std::ostringstream text;
    text << "name: \"" << robot << "_" << law << "\"\nrobot: \"" << robot << "\"\n"
         << "trajectory { builtin: \""
         << (traj.empty() ? std::string(references::thesis_trajectory_for(robot)) : traj) << "\" "
         << (duration.empty() ? "" : "duration_s: " + duration) << " }\n"
         << "controller { law: \"" << law << "\"\n";
    const controllers::ParameterSet starting = controllers::starting_gains(robot, law);
    if (params.empty())  // no gains given: the tested starting gains of this law on this robot
      for (const auto& [name, values] : starting.values()) {
        std::string joined;
        for (double v : values) joined += (joined.empty() ? "" : ",") + std::to_string(v);
        params.push_back(name + "=" + joined);
      }
    for (const auto& p : params) {
      const auto eq = p.find('=');
      if (eq == std::string::npos)
        throw scenarios::ConfigError("--param expects NAME=V[,V…], got '" + p + "'");
      text << "  parameter { name: \"" << p.substr(0, eq) << "\" value: [" << p.substr(eq + 1)
           << "] }\n";
    }
    text << "}\n";
    return scenarios::Scenario::parse("<command line>", text.str());
  }();
  const auto result = scenario.run(csv_dir);
  if (json)
    std::printf("%s\n", scenarios::to_json(result).c_str());
  else
    std::fputs(scenarios::to_table(result).c_str(), stdout);
  for (const auto& c : result.controllers)
    if (c.run.plant_fault) return 1;
  return 0;
}

}  // namespace pkmctl
