#pragma once
// `pkmctl launch --json`'s report, parsed (nlohmann-json): tests assert its fields, not its
// spelling. The report is the output's last JSON document, starting on a line of its own.
#include <string>

#include <nlohmann/json.hpp>

namespace pkm_test {

/// The report in `out` (stdout and stderr together), or a discarded value when there is none.
inline nlohmann::json launch_report(const std::string& out) {
  const auto line = out.rfind("\n{\n");
  const auto begin = line != std::string::npos  ? line + 1
                     : out.rfind("{\n", 0) == 0 ? 0
                                                : out.size();
  const auto end = out.find("\n}", begin);  // the document's closing brace (pretty-printed)
  if (begin == out.size() || end == std::string::npos) return nlohmann::json::value_t::discarded;
  return nlohmann::json::parse(out.substr(begin, end + 2 - begin), nullptr, false);
}

/// The node `name` of a report's "nodes", or null.
inline nlohmann::json node_of(const nlohmann::json& report, const std::string& name) {
  if (report.is_object() && report.contains("nodes"))
    for (const auto& n : report["nodes"])
      if (n.value("node", "") == name) return n;
  return nullptr;
}

}  // namespace pkm_test
