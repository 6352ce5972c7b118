#include "pkm/recording/run_metadata.h"

#include <cstdio>
#include <sstream>

namespace pkm::recording {
namespace {

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ",") + s;
  return out;
}

std::string join(const std::vector<double>& values) {
  std::vector<std::string> items;
  for (double v : values) {
    char b[32];
    std::snprintf(b, sizeof b, "%.17g", v);
    items.emplace_back(b);
  }
  return join(items);
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> items;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) items.push_back(item);
  return items;
}

bool parse_number(const std::string& s, double& v) {
  std::size_t used = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == s.size();
}

}  // namespace

int RunMetadata::axis_slot(std::size_t j) const {
  for (int a = 0; a < 4 && j < axes.size(); ++a)
    if (axes[j] == kAxisNames[a]) return a;
  return -1;
}

std::map<std::string, std::string> RunMetadata::to_map() const {
  std::map<std::string, std::string> m = {
      {"version", version},
      {"graph_name", graph_name},
      {"graph_file", graph_file},
      {"graph_text", graph_text},
      {"robot", robot},
      {"axes", join(axes)},
      {"home", join(home)},
      {"actuator_kinds", join(actuator_kinds)},
      {"redundant", redundant ? "true" : "false"},
      {"robot_text", robot_text},
      {"internal_force_norm_max", join(std::vector<double>{internal_force_norm_max})},
      {"rate_hz", join(std::vector<double>{rate_hz})},
      {"mode", mode},
      {"host", host}};
  for (const auto& [id, names] : estimate_names) m["estimates/" + id] = join(names);
  return m;
}

std::optional<RunMetadata> RunMetadata::from_map(const std::map<std::string, std::string>& values) {
  RunMetadata m;
  auto get = [&](const char* key) {
    const auto it = values.find(key);
    return it == values.end() ? std::string() : it->second;
  };
  m.version = get("version");
  m.graph_name = get("graph_name");
  m.graph_file = get("graph_file");
  m.graph_text = get("graph_text");
  m.robot = get("robot");
  m.axes = split(get("axes"));
  m.actuator_kinds = split(get("actuator_kinds"));
  m.redundant = get("redundant") == "true";
  m.robot_text = get("robot_text");
  m.mode = get("mode");
  m.host = get("host");
  for (const auto& [key, value] : values)
    if (key.rfind("estimates/", 0) == 0) m.estimate_names[key.substr(10)] = split(value);
  for (const auto& item : split(get("home"))) {
    double v = 0;
    if (!parse_number(item, v)) return std::nullopt;
    m.home.push_back(v);
  }
  if (const auto rate = get("rate_hz"); !rate.empty() && !parse_number(rate, m.rate_hz))
    return std::nullopt;
  if (const auto bound = get("internal_force_norm_max");
      !bound.empty() && !parse_number(bound, m.internal_force_norm_max))
    return std::nullopt;
  if (!m.home.empty() && m.home.size() != m.axes.size()) return std::nullopt;
  return m;
}

}  // namespace pkm::recording
