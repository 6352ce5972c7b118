#include "pkm/robots/catalogue.h"

#include <map>

#include "pkm/robots/robot_file.h"
#include "shipped_robots.h"

namespace pkm::robots {
namespace {

const detail::ShippedRobot& shipped(std::string_view name) {
  for (int i = 0; i < detail::kShippedRobotCount; ++i)
    if (name == detail::kShippedRobots[i].name) return detail::kShippedRobots[i];
  std::string valid;
  for (auto n : robot_names()) valid += (valid.empty() ? "" : ", ") + std::string(n);
  throw RobotError("unknown robot '" + std::string(name) + "'; valid robots: " + valid);
}

// Each shipped file parsed and checked once per process (the check walks its workspace).
const std::map<std::string, RobotDescription, std::less<>>& loaded() {
  static const auto robots = [] {
    std::map<std::string, RobotDescription, std::less<>> m;
    for (int i = 0; i < detail::kShippedRobotCount; ++i) {
      const auto& r = detail::kShippedRobots[i];
      m.emplace(
          r.name,
          parse_robot("robots/" + std::string(r.name) + ".pbtxt (shipped)", r.text).description);
    }
    return m;
  }();
  return robots;
}

}  // namespace

std::vector<std::string_view> robot_names() {
  std::vector<std::string_view> names;
  for (int i = 0; i < detail::kShippedRobotCount; ++i)
    names.emplace_back(detail::kShippedRobots[i].name);
  return names;
}

RobotDescription robot_description(std::string_view name) {
  (void)shipped(name);  // the error for an unknown name
  return loaded().find(name)->second;
}

ParallelRobot make_robot(std::string_view name) {
  return ParallelRobot(robot_description(name));
}

std::string shipped_robot_text(std::string_view name) {
  return shipped(name).text;
}

}  // namespace pkm::robots
