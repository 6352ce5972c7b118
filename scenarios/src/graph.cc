#include "pkm/scenarios/graph.h"

#include <arpa/inet.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <google/protobuf/text_format.h>

#include "pkm/config/text_proto.h"
#include "pkm/robots/catalogue.h"
#include "pkm/supervisor/limits.h"
#include "pkm/supervisor/settings.h"

namespace pkm::scenarios {
namespace {

namespace fs = std::filesystem;
using pkm::config::NodeKind;
using Path = std::vector<std::pair<std::string, int>>;

// The checks a trip reaction may name, and those whose reaction must be a stop (after them no
// effort is safe to keep applying): the supervisor's table of checks plus its watchdog.
std::vector<std::string_view> reaction_names(bool must_stop_only) {
  namespace sup = pkm::supervisor;
  std::vector<std::string_view> names;
  for (int c = 0; c < sup::kCheckCount; ++c)
    if (const auto& info = sup::check_info(static_cast<sup::Check>(c));
        info.configurable && (info.must_stop || !must_stop_only))
      names.push_back(info.name);
  names.push_back(sup::kControllerLost);
  return names;
}
const std::vector<std::string_view> kCheckNames = reaction_names(false);
const std::vector<std::string_view> kAlwaysStop = reaction_names(true);

std::string join(const std::vector<std::string_view>& names) {
  std::string out;
  for (auto n : names) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}

// One value for every actuator, or one per actuator, each passing `ok`.
void check_per_actuator(const TextProtoFile* file, const Path& at, const std::string& field,
                        const google::protobuf::RepeatedField<double>& values, int n,
                        bool allow_empty, bool (*ok)(double), const char* expected) {
  auto fail = [&](int index, const std::string& what) {
    if (file) file->fail(at, field, index, what);
    throw ConfigError(field + ": " + what);
  };
  if (values.empty() && allow_empty) return;
  if (values.size() != 1 && values.size() != n)
    fail(0, "expected 1 value or " + std::to_string(n) + " (one per actuator), got " +
                std::to_string(values.size()));
  for (int i = 0; i < values.size(); ++i)
    if (!ok(values[i])) fail(i, expected);
}

}  // namespace

namespace {
// Each node kind's name (graph files, logs, events) and the program that runs one alone.
struct KindNames {
  NodeKind kind;
  const char* name;
  const char* program;
};
constexpr KindNames kKindNames[] = {
    {pkm::config::PLANT_SERVER, "plant_server", "pkm-plant-server"},
    {pkm::config::TRAJECTORY, "trajectory", "pkm-trajectory"},
    {pkm::config::CONTROLLER, "controller", "pkm-controller"},
    {pkm::config::SUPERVISOR, "supervisor", "pkm-supervisor"},
    {pkm::config::LOGGER, "logger", "pkm-logger"},
};
constexpr KindNames kUnset{pkm::config::NODE_KIND_UNSET, "unset", "pkm-unset"};

const KindNames& names_of(NodeKind kind) {
  for (const auto& k : kKindNames)
    if (k.kind == kind) return k;
  return kUnset;
}
}  // namespace

std::string_view to_string(NodeKind kind) {
  return names_of(kind).name;
}

const char* program_name(NodeKind kind) {
  return names_of(kind).program;
}

Graph::Graph(pkm::config::Graph spec, Scenario scenario, fs::path path)
    : spec_(std::move(spec)), scenario_(std::move(scenario)), path_(std::move(path)) {}

Graph Graph::load(const fs::path& path) {
  pkm::config::Graph spec;
  const TextProtoFile file(path, spec);
  return validate(std::move(spec), path, &file);
}

Graph Graph::for_scenario(const fs::path& scenario_file, int controller) {
  pkm::config::Graph spec;
  spec.set_scenario_file(fs::absolute(scenario_file).string());
  const auto scenario = Scenario::load(scenario_file);
  spec.set_name(scenario.spec().name());
  if (controller < 0 || controller >= scenario.spec().controller_size())
    throw ConfigError("controller " + std::to_string(controller) + ": the scenario has " +
                      std::to_string(scenario.spec().controller_size()) + " controller(s)");
  for (auto kind : {pkm::config::TRAJECTORY, pkm::config::CONTROLLER, pkm::config::SUPERVISOR,
                    pkm::config::LOGGER, pkm::config::PLANT_SERVER}) {
    auto* n = spec.add_node();
    n->set_kind(kind);
    n->set_name(std::string(to_string(kind)));
    if (kind == pkm::config::CONTROLLER) n->set_controller(controller);
  }
  return validate(std::move(spec), scenario_file, nullptr);
}

namespace {

// A field of the graph file that fails its check: file:line:column from the text when it is at
// hand (TextProtoFile), else the file and the field.
struct Fail {
  const fs::path& path;
  const TextProtoFile* file;
  [[noreturn]] void operator()(const Path& at, const std::string& field, int index,
                               const std::string& what) const {
    if (file) file->fail(at, field, index, what);
    throw ConfigError(path.string() + ": " + field + ": " + what);
  }
};

// The scenario the graph runs, its loss model replaced by the graph's (plant.command_loss).
Scenario load_scenario(pkm::config::Graph& spec, const fs::path& path, const Fail& fail) {
  if (spec.scenario_file().empty()) fail({}, "scenario_file", -1, "expected a scenario file");
  fs::path scenario_path = spec.scenario_file();
  if (scenario_path.is_relative()) scenario_path = path.parent_path() / scenario_path;
  if (!fs::exists(scenario_path))
    fail({}, "scenario_file", -1, "no such file: " + scenario_path.string());
  Scenario scenario = Scenario::load(scenario_path);  // its own errors name its own file
  spec.set_scenario_file(fs::absolute(scenario_path).lexically_normal().string());
  if (!spec.robot_file().empty()) {  // the graph's robot replaces the scenario's
    fs::path robot_path = spec.robot_file();
    if (robot_path.is_relative()) robot_path = path.parent_path() / robot_path;
    if (!fs::exists(robot_path)) fail({}, "robot_file", -1, "no such file: " + robot_path.string());
    spec.set_robot_file(fs::absolute(robot_path).lexically_normal().string());
    scenario = scenario.with_robot_file(path.string() + ": robot_file", robot_path);
  }
  if (spec.plant().has_command_loss()) {  // the graph's loss model replaces the scenario's
    if (const auto e = command_loss_error(spec.plant().command_loss(), scenario.rate_hz()))
      fail({{"plant", -1}, {"command_loss", -1}}, e->first, -1, e->second);
    std::string text;
    google::protobuf::TextFormat::PrintToString(spec.plant().command_loss(), &text);
    scenario = scenario.with_command_loss(path.string() + ": plant.command_loss", text);
  }
  if (spec.name().empty()) spec.set_name(scenario.spec().name());
  return scenario;
}

// The DDS domain and profile, the plant's pace and hold, and the default cell's nodes.
void check_dds_and_plant(pkm::config::Graph& spec, const fs::path& path, const Fail& fail) {
  if (spec.dds().domain() < 0 || spec.dds().domain() > 232)
    fail({{"dds", -1}}, "domain", -1, "expected a DDS domain id in [0, 232]");
  if (!spec.dds().profile_file().empty()) {
    fs::path p = spec.dds().profile_file();
    if (p.is_relative()) p = path.parent_path() / p;
    if (!fs::exists(p)) fail({{"dds", -1}}, "profile_file", -1, "no such file: " + p.string());
    spec.mutable_dds()->set_profile_file(fs::absolute(p).lexically_normal().string());
  }
  if (spec.plant().lockstep_max_rate_hz() < 0 ||
      !std::isfinite(spec.plant().lockstep_max_rate_hz()))
    fail({{"plant", -1}}, "lockstep_max_rate_hz", -1, "expected a rate ≥ 0 (0: no cap)");
  if (spec.plant().hold_cycles() < 0)
    fail({{"plant", -1}}, "hold_cycles", -1, "expected a cycle count ≥ 0");
  // Every file of a split recording repeats the schemas (≈ 330 kB: the IDL once per topic): a
  // smaller bound would make files of little else.
  const auto& logger = spec.logger();
  if (logger.max_file_seconds() != 0 &&
      !(logger.max_file_seconds() >= 1 && std::isfinite(logger.max_file_seconds())))
    fail({{"logger", -1}}, "max_file_seconds", -1, "expected 0 (no bound) or a duration ≥ 1 s");
  if (logger.max_file_bytes() > 0 && logger.max_file_bytes() < 4 * 1024 * 1024)
    fail({{"logger", -1}}, "max_file_bytes", -1,
         "expected 0 (no bound) or at least 4194304 bytes (4 MiB: every file repeats the "
         "schemas)");
  if (!(logger.chunk_seconds() >= 0 && logger.chunk_seconds() <= 10))
    fail({{"logger", -1}}, "chunk_seconds", -1, "expected 0 (0.5 s) or a duration up to 10 s");
  if (logger.compression_level() < -7 || logger.compression_level() > 19)
    fail({{"logger", -1}}, "compression_level", -1,
         "expected 0 (zstd level 1) or a zstd level from -7 (fastest) to 19 (smallest)");

  // The nodes: defaults, then one name each, the kinds a cell needs.
  if (spec.node().empty()) {
    for (auto kind : {pkm::config::TRAJECTORY, pkm::config::CONTROLLER, pkm::config::SUPERVISOR,
                      pkm::config::LOGGER, pkm::config::PLANT_SERVER}) {
      auto* node = spec.add_node();
      node->set_kind(kind);
      node->set_name(std::string(to_string(kind)));
    }
  }
}

void check_hosts_and_security(pkm::config::Graph& spec, const fs::path& path, const Fail& fail) {
  // The cell machines: unique names and IPv4 addresses. Their DDS configurations are generated
  // (deploy/), so a hand-written profile next to them would be a second truth.
  std::set<std::string> host_names, addresses;
  for (int i = 0; i < spec.host_size(); ++i) {
    const auto& h = spec.host(i);
    const Path hat = {{"host", i}};
    in_addr a{};
    if (h.name().empty() || h.name().find_first_of(" /\t") != std::string::npos)
      fail(hat, "name", -1, "expected a host name (no spaces or slashes)");
    if (!host_names.insert(h.name()).second)
      fail(hat, "name", -1, "host name '" + h.name() + "' is used twice");
    if (inet_pton(AF_INET, h.address().c_str(), &a) != 1)
      fail(hat, "address", -1, "expected the host's IPv4 address, e.g. \"10.0.0.1\"");
    if (!addresses.insert(h.address()).second)
      fail(hat, "address", -1, "address " + h.address() + " is used by another host");
  }
  if (spec.host_size() > 0 && !spec.dds().profile_file().empty())
    fail({{"dds", -1}}, "profile_file", -1,
         "a graph with hosts generates every host's DDS configuration; drop profile_file");
  if (!spec.dds().security().empty()) {
    // Resolved here; its files are checked by each node as it starts (it may not exist yet:
    // `pkmctl security init GRAPH` makes it).
    fs::path p = spec.dds().security();
    if (p.is_relative()) p = path.parent_path() / p;
    spec.mutable_dds()->set_security(fs::absolute(p).lexically_normal().string());
    // Secure handshakes between Fast DDS 2.9 and Cyclone 0.10 do not complete (deploy/dds/
    // README.md): a secure graph runs one vendor.
    for (int i = 0; i < spec.node_size(); ++i)
      if (spec.node(i).backend() != pkm::config::DDS_BACKEND_DEFAULT &&
          spec.node(i).backend() != spec.dds().backend())
        fail({{"node", i}}, "backend", -1,
             "a secure graph (dds.security) runs one DDS vendor: the graph's own");
  }
}

// The nodes: one name each, a host of the graph's (when it has hosts), a controller of the
// scenario's, sane fault injections.
std::vector<GraphNode> make_nodes(const pkm::config::Graph& spec, int controllers,
                                  const Fail& fail) {
  std::vector<GraphNode> nodes;
  std::set<std::string> names;
  for (int i = 0; i < spec.node_size(); ++i) {
    const auto& s = spec.node(i);
    const Path at = {{"node", i}};
    if (s.kind() == pkm::config::NODE_KIND_UNSET)
      fail(at, "kind", -1,
           "expected a node kind: PLANT_SERVER, TRAJECTORY, CONTROLLER, SUPERVISOR or LOGGER");
    GraphNode node{s.name(),
                   s.kind(),
                   s.host(),
                   s.controller(),
                   s.controller_id(),
                   s.inject(),
                   s.has_cpu() ? s.cpu() : -1,
                   backend_name(s.backend())};
    if (s.cpu() < -1) fail(at, "cpu", -1, "expected a CPU number ≥ 0 (or -1: not pinned)");
    if (s.has_inject() && s.kind() != pkm::config::CONTROLLER)
      fail(at, "inject", -1, "only a controller node injects faults");
    if (s.inject().cycles() < 0) fail({{"node", i}, {"inject", -1}}, "cycles", -1, "expected ≥ 0");
    if (s.inject().every() < 0) fail({{"node", i}, {"inject", -1}}, "every", -1, "expected ≥ 0");
    if (s.inject().kind() == pkm::config::FaultInjection::STALL &&
        !(s.inject().value() > 0 && s.inject().value() <= 10))
      fail({{"node", i}, {"inject", -1}}, "value", -1, "a STALL lasts value seconds, in (0, 10]");
    if (node.name.empty()) node.name = std::string(to_string(s.kind()));
    if (!names.insert(node.name).second)
      fail(at, "name", -1, "node name '" + node.name + "' is used twice");
    if (node.host == "localhost") node.host.clear();
    if (spec.host_size() > 0 &&
        std::none_of(spec.host().begin(), spec.host().end(),
                     [&](const auto& h) { return h.name() == node.host; })) {
      std::vector<std::string_view> valid;
      for (const auto& h : spec.host()) valid.push_back(h.name());
      fail(at, "host", -1,
           (node.host.empty() ? std::string("expected the node's host")
                              : "no host '" + node.host + "' in the graph") +
               " (a graph with hosts places every node); expected one of: " + join(valid));
    }
    if (s.kind() == pkm::config::CONTROLLER) {
      if (s.controller() < 0 || s.controller() >= controllers)
        fail(at, "controller", -1,
             "expected a controller index in [0, " + std::to_string(controllers - 1) +
                 "] of the scenario");
      if (node.controller_id.empty()) node.controller_id = "c" + std::to_string(s.controller());
      if (node.controller_id.size() > 32)
        fail(at, "controller_id", -1, "expected at most 32 characters");
    }
    nodes.push_back(node);
  }
  return nodes;
}

// The kinds a cell needs, and the only path to the drives on one host.
void check_kinds_and_drive_path(const pkm::config::Graph& spec, const std::vector<GraphNode>& nodes,
                                const Fail& fail) {
  std::array<int, 6> count{};
  for (const auto& node : nodes) ++count[node.kind];
  for (auto kind : {pkm::config::PLANT_SERVER, pkm::config::TRAJECTORY, pkm::config::SUPERVISOR,
                    pkm::config::LOGGER})
    if (count[kind] != 1)
      fail({}, "node", 0,
           "expected exactly one " + std::string(to_string(kind)) + " node, got " +
               std::to_string(count[kind]));
  if (count[pkm::config::CONTROLLER] < 1) fail({}, "node", 0, "expected at least one controller");
  // The only path to the drives never crosses the network: no partition can separate the
  // drives from their safety checks (a lost supervisor is the drives' watchdog's to handle).
  {
    auto first = [&](NodeKind kind) {
      return *std::find_if(nodes.begin(), nodes.end(),
                           [&](const auto& n) { return n.kind == kind; });
    };
    const auto plant = first(pkm::config::PLANT_SERVER);
    const auto supervisor = first(pkm::config::SUPERVISOR);
    if (plant.host != supervisor.host) {
      int at = 0;
      while (spec.node(at).kind() != pkm::config::SUPERVISOR) ++at;
      fail({{"node", at}}, "host", -1,
           "the supervisor runs on the plant_server's host ('" + plant.host +
               "'): the path to the drives must not cross the network");
    }
  }
}

// The controller that drives from the start (the first controller by default), and the
// standbys the supervisor fails over to.
std::string active_controller_of(const pkm::config::Graph& spec,
                                 const std::vector<GraphNode>& nodes, int effort_deadline,
                                 const Fail& fail) {
  std::set<std::string> ids;
  for (const auto& node : nodes)
    if (node.kind == pkm::config::CONTROLLER && !ids.insert(node.controller_id).second)
      fail({}, "node", 0, "controller_id '" + node.controller_id + "' is used twice");
  std::string active = spec.active_controller();
  if (active.empty()) {
    active = std::find_if(nodes.begin(), nodes.end(), [](const auto& n) {
               return n.kind == pkm::config::CONTROLLER;
             })->controller_id;
  } else if (!ids.count(active)) {
    std::vector<std::string_view> valid(ids.begin(), ids.end());
    fail({}, "active_controller", -1,
         "no controller node has id '" + active + "'; expected one of: " + join(valid));
  }

  // Failover: standbys that exist, once each. The controller active at the start may be one: it
  // is a standby once another is swapped in (the known-good law to fall back on).
  {
    std::set<std::string> standbys;
    for (int i = 0; i < spec.supervisor().failover_size(); ++i) {
      const std::string& id = spec.supervisor().failover(i);
      const Path sat = {{"supervisor", -1}};
      if (!ids.count(id)) {
        std::vector<std::string_view> valid(ids.begin(), ids.end());
        fail(sat, "failover", i,
             "no controller node has id '" + id + "'; expected one of: " + join(valid));
      }
      if (!standbys.insert(id).second) fail(sat, "failover", i, "'" + id + "' is listed twice");
    }
    if (spec.supervisor().has_failover_after_cycles() &&
        (spec.supervisor().failover_after_cycles() < 1 ||
         spec.supervisor().failover_after_cycles() > effort_deadline))
      fail({{"supervisor", -1}}, "failover_after_cycles", -1,
           "expected a cycle count from 1 to effort_deadline_cycles (" +
               std::to_string(effort_deadline) + ")");
  }
  return active;
}

// The supervisor's limits: sizes against the robot, signs, finite bounds.
void check_supervisor_limits(const pkm::config::Graph& spec, int n, const TextProtoFile* file,
                             const Fail& fail) {
  const auto& sup = spec.supervisor();
  const Path at = {{"supervisor", -1}};
  auto positive = [](double v) { return v > 0 && std::isfinite(v); };
  auto finite = [](double v) { return std::isfinite(v); };
  check_per_actuator(file, at, "effort_max", sup.effort_max(), n, true, +positive,
                     "expected an effort limit > 0");
  check_per_actuator(file, at, "effort_rate_max", sup.effort_rate_max(), n, true, +positive,
                     "expected a rate limit > 0 per second");
  check_per_actuator(file, at, "q_min", sup.q_min(), n, true, +finite, "expected a finite value");
  check_per_actuator(file, at, "q_max", sup.q_max(), n, true, +finite, "expected a finite value");
  if (sup.q_min().empty() != sup.q_max().empty())
    fail(at, sup.q_min().empty() ? "q_max" : "q_min", 0, "expected both q_min and q_max");
  for (int i = 0; i < n && !sup.q_min().empty(); ++i) {
    const double lo = sup.q_min(sup.q_min_size() == 1 ? 0 : i);
    const double hi = sup.q_max(sup.q_max_size() == 1 ? 0 : i);
    if (!(lo < hi)) fail(at, "q_max", sup.q_max_size() == 1 ? 0 : i, "expected q_max > q_min");
  }
  check_per_actuator(file, at, "q_dot_max", sup.q_dot_max(), n, true, +positive,
                     "expected a joint rate limit > 0");
  if (sup.has_workspace()) {
    const auto& w = sup.workspace();
    const Path wat = {{"supervisor", -1}, {"workspace", -1}};
    if (w.cylinder_radius() > 0) {
      if (w.cylinder_center_xy_size() != 2)
        fail(wat, "cylinder_center_xy", 0, "expected 2 values (x, y) in m");
      if (!(w.z_min() < w.z_max())) fail(wat, "z_max", -1, "expected z_max > z_min");
    } else {
      if (w.box_min_size() != 3) fail(wat, "box_min", 0, "expected 3 values (x, y, z) in m");
      if (w.box_max_size() != 3) fail(wat, "box_max", 0, "expected 3 values (x, y, z) in m");
      for (int i = 0; i < 3; ++i)
        if (!(w.box_min(i) < w.box_max(i))) fail(wat, "box_max", i, "expected box_max > box_min");
    }
  }
  // Fail closed: a bound that is NaN or infinite would switch the check off silently.
  if (!(sup.internal_force_norm_max() >= 0 && std::isfinite(sup.internal_force_norm_max())))
    fail(at, "internal_force_norm_max", -1, "expected a finite bound ≥ 0 (0: off)");
  if (!(sup.internal_force_component_max() >= 0 &&
        std::isfinite(sup.internal_force_component_max())))
    fail(at, "internal_force_component_max", -1, "expected a finite bound ≥ 0 (0: off)");
}

// The trip reactions (known checks, a stop where no effort is safe) and the supervisor's times.
void check_reactions_and_times(const pkm::config::Graph& spec, const Fail& fail) {
  const auto& sup = spec.supervisor();
  const Path at = {{"supervisor", -1}};
  for (int i = 0; i < sup.reaction_size(); ++i) {
    const auto& r = sup.reaction(i);
    const Path rat = {{"supervisor", -1}, {"reaction", i}};
    if (std::find(kCheckNames.begin(), kCheckNames.end(), r.check()) == kCheckNames.end())
      fail(rat, "check", -1,
           "unknown check '" + r.check() + "'; expected one of: " + join(kCheckNames));
    if (!r.has_stop())
      fail(
          rat, "check", -1,
          "expected a stop for '" + r.check() + "' (STOP_NONE, STOP_CAT0, STOP_CAT1 or STOP_CAT2)");
    if (r.stop() == pkm::config::STOP_NONE &&
        std::find(kAlwaysStop.begin(), kAlwaysStop.end(), r.check()) != kAlwaysStop.end())
      fail(rat, "stop", -1,
           "'" + r.check() +
               "' must stop (STOP_CAT0, STOP_CAT1 or STOP_CAT2): there is no safe "
               "effort to keep applying");
  }
  if (sup.swap_handover_s() < 0 || !std::isfinite(sup.swap_handover_s()))
    fail(at, "swap_handover_s", -1, "expected a duration ≥ 0 s");
  namespace sv = pkm::supervisor;
  const Path resume = {{"supervisor", -1}, {"resume", -1}};
  auto check = [&](const Path& path, const sv::DurationSetting& setting, bool has, double value) {
    if (has && !setting.accepts(value))
      fail(path, std::string(setting.name), -1, setting.expected());
  };
  check(at, sv::kStandbyWait, sup.has_standby_wait_s(), sup.standby_wait_s());
  check(at, sv::kSaturationTripAfter, sup.has_sustained_saturation_s(),
        sup.sustained_saturation_s());
  check(resume, sv::kResumeLead, sup.resume().has_lead_s(), sup.resume().lead_s());
  check(resume, sv::kReentry, sup.resume().has_reentry_s(), sup.resume().reentry_s());
  if (sup.effort_deadline_cycles() < 0)
    fail(at, "effort_deadline_cycles", -1, "expected a cycle count ≥ 1 (0: default 5)");
}

// The watchdogs, and the controlled stop's bounds (its window fits the stop's inline buffer).
void check_watchdogs_and_stop(const pkm::config::Graph& spec, const Scenario& scenario,
                              const Fail& fail) {
  const double rate_hz = scenario.rate_hz();
  const auto& sup = spec.supervisor();
  const Path at = {{"supervisor", -1}};
  // The watchdogs, bounded and ordered: the drives hold a stale torque for at most 0.5 s, and
  // the supervisor notices a lost controller (and stops as configured) before they give up.
  {
    // (the defaults as hold_cycles() and effort_deadline_cycles() give them: spec_ is not set yet)
    const int hold = spec.plant().hold_cycles() > 0 ? spec.plant().hold_cycles() : 10;
    const int deadline = sup.effort_deadline_cycles() > 0 ? sup.effort_deadline_cycles() : 5;
    const int hold_max = std::max(2, static_cast<int>(0.5 * rate_hz));
    if (hold > hold_max)
      fail({{"plant", -1}}, "hold_cycles", -1,
           "expected at most " + std::to_string(hold_max) + " cycles (0.5 s at " +
               std::to_string(static_cast<int>(rate_hz)) + " Hz)");
    if (deadline >= hold)
      fail(at, "effort_deadline_cycles", -1,
           "expected fewer cycles than the plant's hold_cycles (" + std::to_string(hold) +
               "): a lost controller must get the controlled stop before the drives' watchdog "
               "removes torque");
    // A delayed command older than the drives would hold one is never applied.
    if (const int delay = scenario.spec().plant().drives().command_loss().delay_cycles();
        delay > hold)
      fail({{"plant", -1}, {"command_loss", -1}}, "delay_cycles", -1,
           "expected at most the plant's hold_cycles (" + std::to_string(hold) +
               "): the drives apply no command older than they would hold one");
    if (sup.has_late_effort_cycles() &&
        (sup.late_effort_cycles() < 0 || sup.late_effort_cycles() > deadline))
      fail(at, "late_effort_cycles", -1,
           "expected a cycle count from 0 to effort_deadline_cycles (" + std::to_string(deadline) +
               "): an effort later than the deadline answers a controller already lost");
  }
  const auto& stop = sup.controlled_stop();
  for (auto [field, value] : {std::pair{"max_deceleration", stop.max_deceleration()},
                              {"max_jerk", stop.max_jerk()},
                              {"max_angular_deceleration", stop.max_angular_deceleration()},
                              {"max_angular_jerk", stop.max_angular_jerk()},
                              {"standstill_speed", stop.standstill_speed()},
                              {"standstill_window_s", stop.standstill_window_s()},
                              {"hold_drift_max_m", stop.hold_drift_max_m()}})
    if (value < 0 || !std::isfinite(value))
      fail({{"supervisor", -1}, {"controlled_stop", -1}}, field, -1,
           "expected a value ≥ 0 (0: the default)");
  if (stop.standstill_window_s() > 0) {
    // The stop keeps the window's poses inline (at most kMaxStandstillCycles).
    const int most = pkm::supervisor::kMaxStandstillCycles;
    const double cycles = stop.standstill_window_s() * rate_hz;
    if (stop.standstill_cycles() > 0)
      fail({{"supervisor", -1}, {"controlled_stop", -1}}, "standstill_window_s", -1,
           "give standstill_cycles or standstill_window_s, not both");
    if (cycles > most)
      fail({{"supervisor", -1}, {"controlled_stop", -1}}, "standstill_window_s", -1,
           "expected at most " + std::to_string(most) + " cycles (" +
               std::to_string(most / rate_hz) + " s at " +
               std::to_string(static_cast<int>(rate_hz)) + " Hz)");
  }
}

}  // namespace

Graph Graph::validate(pkm::config::Graph spec, const fs::path& path, const TextProtoFile* file) {
  const Fail fail{path, file};
  Scenario scenario = load_scenario(spec, path, fail);
  const int n = scenario.robot().num_actuators();
  check_dds_and_plant(spec, path, fail);
  check_hosts_and_security(spec, path, fail);
  Graph g(spec, std::move(scenario), path);
  g.hosts_.assign(spec.host().begin(), spec.host().end());
  g.nodes_ = make_nodes(spec, g.scenario_.spec().controller_size(), fail);
  check_kinds_and_drive_path(spec, g.nodes_, fail);
  g.active_controller_ = active_controller_of(spec, g.nodes_, g.effort_deadline_cycles(), fail);
  check_supervisor_limits(spec, n, file, fail);
  check_reactions_and_times(spec, fail);
  check_watchdogs_and_stop(spec, g.scenario_, fail);
  g.spec_ = spec;
  g.validate_processes(path, file);
  return g;
}

// The `process` sections: named once (not like a node either), each node in at most one, all of
// one process's nodes on one host (a process runs on one machine).
void Graph::validate_processes(const fs::path& path, const TextProtoFile* file) {
  auto fail = [&](const Path& at, const std::string& field, int index, const std::string& what) {
    if (file) file->fail(at, field, index, what);
    throw ConfigError(path.string() + ": process." + field + ": " + what);
  };
  std::set<std::string> names;
  std::map<std::string, std::string> owner;  // node → process
  for (int i = 0; i < spec_.process_size(); ++i) {
    const auto& p = spec_.process(i);
    const Path at = {{"process", i}};
    if (p.name().empty() || p.name().find_first_of(" /\t") != std::string::npos)
      fail(at, "name", -1, "expected a process name (no spaces or slashes)");
    if (!names.insert(p.name()).second)
      fail(at, "name", -1, "process name '" + p.name() + "' is used twice");
    if (std::any_of(nodes_.begin(), nodes_.end(),
                    [&](const GraphNode& n) { return n.name == p.name(); }))
      fail(at, "name", -1, "'" + p.name() + "' names a node: a process needs a name of its own");
    if (p.node().empty()) fail(at, "node", -1, "expected the nodes the process hosts");
    GraphProcess process{p.name(), {}, {}, p.inline_controllers()};
    for (int j = 0; j < p.node_size(); ++j) {
      const auto it = std::find_if(nodes_.begin(), nodes_.end(),
                                   [&](const GraphNode& n) { return n.name == p.node(j); });
      if (it == nodes_.end()) {
        std::vector<std::string_view> valid;
        for (const auto& n : nodes_) valid.push_back(n.name);
        fail(at, "node", j,
             "no node '" + p.node(j) + "' in the graph; expected one of: " + join(valid));
      }
      if (const auto [o, fresh] = owner.emplace(p.node(j), p.name()); !fresh)
        fail(at, "node", j, "node '" + p.node(j) + "' is already in process '" + o->second + "'");
      if (j > 0 && it->host != process.host)
        fail(at, "node", j,
             "node '" + p.node(j) + "' runs on host '" + it->host +
                 "', the process's other nodes on '" + process.host +
                 "': a process runs on one host");
      process.host = it->host;
    }
    for (const auto& n : nodes_)  // in the graph's order: the host starts them so
      if (owner.count(n.name) && owner[n.name] == p.name()) process.nodes.push_back(n.name);
    processes_.push_back(process);
  }
}

const GraphProcess* Graph::process_of(std::string_view node) const {
  for (const auto& p : processes_)
    if (std::find(p.nodes.begin(), p.nodes.end(), node) != p.nodes.end()) return &p;
  return nullptr;
}

const GraphProcess& Graph::process(std::string_view name) const {
  for (const auto& p : processes_)
    if (p.name == name) return p;
  std::vector<std::string_view> names;
  for (const auto& p : processes_) names.push_back(p.name);
  throw ConfigError(path_.string() + ": no process '" + std::string(name) + "' in the graph" +
                    (names.empty() ? std::string(" (it has no process sections)")
                                   : "; expected one of: " + join(names)));
}

std::string Graph::name() const {
  return spec_.name();
}

const GraphNode& Graph::node(std::string_view name) const {
  for (const auto& n : nodes_)
    if (n.name == name) return n;
  std::vector<std::string_view> names;
  for (const auto& n : nodes_) names.push_back(n.name);
  throw ConfigError(path_.string() + ": no node '" + std::string(name) +
                    "' in the graph; expected one of: " + join(names));
}

std::vector<GraphNode> Graph::nodes_of(NodeKind kind) const {
  std::vector<GraphNode> out;
  for (const auto& n : nodes_)
    if (n.kind == kind) out.push_back(n);
  return out;
}

std::string Graph::prefix() const {
  return spec_.dds().prefix().empty() ? "cell/" : spec_.dds().prefix();
}
std::string Graph::profile_name() const {
  return spec_.dds().profile().empty() ? "pkm_loopback" : spec_.dds().profile();
}
std::string Graph::profile_file() const {
  return spec_.dds().profile_file();
}
std::string machine_name() {
  char name[256] = {};
  gethostname(name, sizeof name - 1);
  return name;
}

std::string backend_name(pkm::config::DdsBackend backend) {
  switch (backend) {
    case config::FASTDDS:
      return "fastdds";
    case config::CYCLONE:
      return "cyclone";
    default:
      return "";
  }
}
std::string Graph::backend() const {
  return backend_name(spec_.dds().backend());
}
std::string Graph::backend_of(const GraphNode& node) const {
  return node.backend.empty() ? backend() : node.backend;
}

const pkm::config::HostSpec* Graph::host(std::string_view name) const {
  for (const auto& h : hosts_)
    if (h.name() == name) return &h;
  return nullptr;
}

const pkm::config::HostSpec* Graph::this_host(std::string_view requested) const {
  if (hosts_.empty()) return nullptr;
  if (!requested.empty()) {
    if (const auto* h = host(requested)) return h;
    std::vector<std::string_view> valid;
    for (const auto& h : hosts_) valid.push_back(h.name());
    throw ConfigError(path_.string() + ": no host '" + std::string(requested) +
                      "' in the graph; expected one of: " + join(valid));
  }
  const std::string name = machine_name();
  if (const auto* h = host(name)) return h;
  if (std::all_of(hosts_.begin(), hosts_.end(),
                  [](const auto& h) { return h.address().rfind("127.", 0) == 0; }))
    return &hosts_.front();
  std::vector<std::string_view> valid;
  for (const auto& h : hosts_) valid.push_back(h.name());
  throw ConfigError(path_.string() + ": this machine (" + name +
                    ") is none of the graph's hosts; say which with --host: " + join(valid));
}
int Graph::hold_cycles() const {
  return spec_.plant().hold_cycles() > 0 ? spec_.plant().hold_cycles() : 10;
}
double Graph::swap_handover_s() const {
  const auto& sup = spec_.supervisor();
  return sup.has_swap_handover_s() ? sup.swap_handover_s() : 0.05;
}

int Graph::effort_deadline_cycles() const {
  return spec_.supervisor().effort_deadline_cycles() > 0
             ? spec_.supervisor().effort_deadline_cycles()
             : 5;
}
int Graph::failover_after_cycles() const {
  if (spec_.supervisor().has_failover_after_cycles())
    return spec_.supervisor().failover_after_cycles();
  // [issue 25] Not 3 cycles: on a 2-vCPU host an active controller pinned with the loop is 2–4
  // periods behind a standby a few times a run at 1 kHz, and 3 states (6 ms) at 500 Hz under
  // load, with nothing lost (bench/failover_stalls.sh); 20 ms costs a take-over about one burst of
  // 20 held commands (RMSE_T 1.07× for two on the main job, pkmctl sim --command-loss).
  const long cycles = std::max(1L, std::lround(kDefaultFailoverAfterS * scenario_.rate_hz()));
  return static_cast<int>(std::min<long>(cycles, effort_deadline_cycles()));
}
int Graph::late_effort_cycles() const {
  return spec_.supervisor().has_late_effort_cycles() ? spec_.supervisor().late_effort_cycles()
                                                     : effort_deadline_cycles();
}

std::string Graph::effective_text(int domain, const std::string& prefix,
                                  std::optional<pkm::config::LoopMode> mode) const {
  pkm::config::Graph out = spec_;
  if (mode) out.set_mode(*mode);
  out.mutable_dds()->set_domain(domain);
  out.mutable_dds()->set_prefix(prefix);
  out.set_active_controller(active_controller_);
  out.clear_node();
  for (const auto& n : nodes_) {
    auto* s = out.add_node();
    s->set_name(n.name);
    s->set_kind(n.kind);
    s->set_host(n.host);
    s->set_controller(n.controller);
    s->set_controller_id(n.controller_id);
    if (n.inject.kind() != pkm::config::FaultInjection::NONE) *s->mutable_inject() = n.inject;
    if (n.cpu >= 0) s->set_cpu(n.cpu);
    if (n.backend == "fastdds") s->set_backend(pkm::config::FASTDDS);
    if (n.backend == "cyclone") s->set_backend(pkm::config::CYCLONE);
  }
  std::string text;
  google::protobuf::TextFormat::PrintToString(out, &text);
  return "# Effective graph (defaults filled in) of " + path_.string() + "\n" + text;
}

}  // namespace pkm::scenarios
