#pragma once
// What `pkmctl launch` reports of a run, made from typed messages only — the nodes' statuses,
// the events, the plant's RunResult (latency included) and the supervisor's ActiveController —
// so that it says the same of a plant on any host, and no event's wording is an interface.
// Pure: the launch collects the messages, this judges and prints them.
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <pkm/msg/pkm_msgs.h>
#include <nlohmann/json.hpp>

namespace pkmctl {

/// One node of the run: the process that hosted it (itself, or a graph `process`) and how it
/// ended.
struct NodeOutcome {
  std::string node, process;
  int exit = -1;                               ///< the process's exit code, or 128 + signal
  std::optional<pkm::msg::NodeStatus> status;  ///< its last status (none: never reported)
};

struct RunReport {
  std::string graph, scenario, robot, run_dir;
  std::string controller;  ///< the graph's active controller
  bool realtime = false, interrupted = false;
  bool open_ended = false;  ///< no trajectory: the cell ran until it was stopped
  std::vector<NodeOutcome> nodes;
  std::vector<pkm::msg::Event> events;        ///< in arrival order
  std::optional<pkm::msg::RunResult> result;  ///< none: the plant died before its end
  std::optional<pkm::msg::ActiveController> active;
  std::string report_page;   ///< the run's report (pkmctl report), "" when none was made
  std::string report_error;  ///< why not, when it was asked for
};

/// The stop that ended the run: the first stop (trip, watchdog, operator) after the last
/// REASON_RESUMED (a reset whose resume cycle was reached), or null — whatever the exit codes
/// say (a supervisor that stopped the robot exits 0).
const pkm::msg::Event* final_stop(const std::vector<pkm::msg::Event>& events);
/// The run did what was asked: not interrupted, no stop left standing, every process exit 0. An
/// open-ended run is asked to run until it is stopped: its Ctrl-C and the stop to rest that
/// ends it (REASON_SHUTDOWN) are what was asked.
bool ok(const RunReport& report);
/// The report as JSON (schema: apps/pkmctl/README.md, "pkmctl launch --json").
nlohmann::ordered_json to_json(const RunReport& report);
/// The report for people.
void print_text(const RunReport& report, std::FILE* out);

}  // namespace pkmctl
