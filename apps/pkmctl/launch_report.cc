#include "launch_report.h"

namespace pkmctl {
namespace {

using json = nlohmann::ordered_json;  // keys in the order written

const char* state_name(pkm::msg::NodeState s) {
  switch (s) {
    case pkm::msg::NODE_STARTING:
      return "starting";
    case pkm::msg::NODE_READY:
      return "ready";
    case pkm::msg::NODE_RUNNING:
      return "running";
    case pkm::msg::NODE_STANDBY:
      return "standby";
    case pkm::msg::NODE_HOLDING:
      return "holding";
    case pkm::msg::NODE_STOPPING:
      return "stopping";
    case pkm::msg::NODE_STOPPED:
      return "stopped";
    case pkm::msg::NODE_FAULT:
      return "fault";
  }
  return "unknown";
}

int category(pkm::msg::StopCategory c) {
  return c == pkm::msg::STOP_CAT0 ? 0 : c == pkm::msg::STOP_CAT1 ? 1 : 2;
}

// How the controller driving at the end got there: "swap", "failover", or "" (the graph's own).
std::string change_of(const RunReport& r) {
  if (!r.active) return "";
  if (r.active->reason() == pkm::msg::REASON_FAILOVER) return "failover";
  if (r.active->reason() == pkm::msg::REASON_SWAP) return "swap";
  return "";
}

json node_json(const NodeOutcome& n) {
  const auto* s = n.status ? &*n.status : nullptr;
  return {{"node", n.node},
          {"exit", n.exit},
          {"state", s ? state_name(s->state()) : "unknown"},
          {"cycles", s ? s->cycle() : 0},
          {"deadline_misses", s ? s->deadline_misses() : 0},
          {"events", s ? s->events() : 0},
          {"process", n.process}};
}

json plant_json(const pkm::msg::RunResult& r) {
  return {{"samples", r.samples()},
          {"rmse_translation_mm", r.rmse_translation_mm()},
          {"rmse_rotation_deg", r.rmse_rotation_deg()},
          {"rmse_joint", r.rmse_joint()},
          {"missed_commands", r.missed_commands()},
          {"clock_slips", r.clock_slips()},
          {"slipped_ms", r.slipped_ms()},
          {"fault", r.fault()}};
}

json latency_json(const std::optional<pkm::msg::RunResult>& r) {
  if (!r || r->latency_count() == 0) return nullptr;
  return {{"count", r->latency_count()},
          {"median", r->latency_median_us()},
          {"p99", r->latency_p99_us()},
          {"p99_9", r->latency_p999_us()},
          {"max", r->latency_max_us()}};
}

std::string latency_text(const std::optional<pkm::msg::RunResult>& r) {
  if (!r || r->latency_count() == 0) return "(none)";
  char b[200];
  std::snprintf(b, sizeof b, "median %.0f µs, p99 %.0f µs, p99.9 %.0f µs, max %.0f µs (%lld)",
                r->latency_median_us(), r->latency_p99_us(), r->latency_p999_us(),
                r->latency_max_us(), static_cast<long long>(r->latency_count()));
  return b;
}

// The criteria to the last digit (a lockstep run equals the in-process one digit for digit).
std::string plant_text(const std::optional<pkm::msg::RunResult>& r) {
  if (!r) return "(no result: the plant ended before its run did)";
  char b[400];
  std::snprintf(b, sizeof b,
                "%lld samples scored, RMSE_T %.17g mm, RMSE_R %.17g°, RMSE_J %.17g, %lld missed "
                "commands, %lld clock slips (%.3f ms)%s",
                static_cast<long long>(r->samples()), r->rmse_translation_mm(),
                r->rmse_rotation_deg(), r->rmse_joint(),
                static_cast<long long>(r->missed_commands()),
                static_cast<long long>(r->clock_slips()), r->slipped_ms(),
                r->fault() ? ", FAULT (the plant stopped the run)" : "");
  return b;
}

}  // namespace

const pkm::msg::Event* final_stop(const std::vector<pkm::msg::Event>& events) {
  const pkm::msg::Event* stop = nullptr;
  for (const auto& e : events) {
    if (e.stop() != pkm::msg::STOP_NONE && !stop) stop = &e;
    if (e.reason() == pkm::msg::REASON_RESUMED) stop = nullptr;  // running again
  }
  return stop;
}

bool ok(const RunReport& r) {
  bool all_exit_0 = true;
  for (const auto& n : r.nodes) all_exit_0 = all_exit_0 && n.exit == 0;
  const auto* stop = final_stop(r.events);
  if (r.open_ended) return all_exit_0 && (!stop || stop->reason() == pkm::msg::REASON_SHUTDOWN);
  return !r.interrupted && !stop && all_exit_0;
}

json to_json(const RunReport& r) {
  json j = {{"graph", r.graph},
            {"scenario", r.scenario},
            {"mode", r.realtime ? "realtime" : "lockstep"},
            {"run_dir", r.run_dir},
            {"report", r.report_page.empty() ? json(nullptr) : json(r.report_page)},
            {"interrupted", r.interrupted},
            {"open_ended", r.open_ended},
            {"ok", ok(r)},
            {"nodes", json::array()},
            {"events", json::array()}};
  for (const auto& n : r.nodes) j["nodes"].push_back(node_json(n));
  for (const auto& e : r.events)
    j["events"].push_back({{"node", e.node().c_str()},
                           {"cycle", e.cycle()},
                           {"reason", static_cast<int>(e.reason())},
                           {"stop", static_cast<int>(e.stop())},
                           {"text", e.text().c_str()}});
  const std::string change = change_of(r);
  j["active"] = {{"controller", r.active ? r.active->controller_id().c_str() : r.controller},
                 {"since", !change.empty() ? r.active->seq() : 0},
                 {"by", change.empty() ? "graph" : change}};
  j["stop"] = nullptr;
  if (const auto* s = final_stop(r.events))
    j["stop"] = {{"node", s->node().c_str()},
                 {"cycle", s->cycle()},
                 {"seq", s->seq()},
                 {"reason", static_cast<int>(s->reason())},
                 {"category", category(s->stop())},
                 {"text", s->text().c_str()}};
  j["latency_us"] = latency_json(r.result);
  j["plant"] = r.result ? plant_json(*r.result) : json(nullptr);
  return j;
}

void print_text(const RunReport& r, std::FILE* out) {
  const auto* stop = final_stop(r.events);
  const bool stopped_as_asked = r.open_ended && ok(r);  // an open-ended run ends so
  std::fprintf(out, "cell %s (%s, %s, active controller %s): %s\n", r.graph.c_str(),
               r.robot.c_str(), r.realtime ? "realtime" : "lockstep", r.controller.c_str(),
               stopped_as_asked ? "ended as asked (open-ended: stopped, brought to rest)"
               : r.interrupted  ? "interrupted"
               : stop           ? "STOPPED"
                                : "finished");
  if (const std::string change = change_of(r); !change.empty())
    std::fprintf(out, "  active at the end: %s (%s at cycle %llu)\n",
                 r.active->controller_id().c_str(), change.c_str(),
                 static_cast<unsigned long long>(r.active->seq()));
  if (stop && !stopped_as_asked)
    std::fprintf(out, "  stopped: category %d by %s at cycle %llu: %s\n", category(stop->stop()),
                 stop->node().c_str(), static_cast<unsigned long long>(stop->seq()),
                 stop->text().c_str());
  std::fprintf(out, "  %-14s %5s  %-9s %8s %9s %7s\n", "node", "exit", "state", "cycles",
               "deadline", "events");
  for (const auto& n : r.nodes) {
    const auto* s = n.status ? &*n.status : nullptr;
    std::fprintf(out, "  %-14s %5d  %-9s %8llu %9llu %7llu%s\n", n.node.c_str(), n.exit,
                 s ? state_name(s->state()) : "unknown", s ? (unsigned long long)s->cycle() : 0ull,
                 s ? (unsigned long long)s->deadline_misses() : 0ull,
                 s ? (unsigned long long)s->events() : 0ull,
                 n.process == n.node ? "" : ("  (in process " + n.process + ")").c_str());
  }
  for (const auto& e : r.events)
    std::fprintf(out, "  event: %s, cycle %llu: %s\n", e.node().c_str(),
                 static_cast<unsigned long long>(e.cycle()), e.text().c_str());
  std::fprintf(out, "  plant: %s\n  state→command latency: %s\n  logs: %s\n",
               plant_text(r.result).c_str(), latency_text(r.result).c_str(), r.run_dir.c_str());
  if (!r.report_page.empty()) std::fprintf(out, "  report: %s\n", r.report_page.c_str());
  if (!r.report_error.empty())
    std::fprintf(out, "  report: not made: %s\n", r.report_error.c_str());
}

}  // namespace pkmctl
