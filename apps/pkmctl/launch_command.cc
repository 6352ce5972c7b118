// pkmctl launch: starts this host's nodes of a graph file (or of the default cell of a scenario),
// shows progress from the state and status topics, stops them at the end or on Ctrl-C, and
// reports per node its exit code, cycles, deadline misses and events, the RMSE and latency.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <pkm/msg/pkm_msgs.h>

#include "pkm/plant_server/cycle_record.h"

#include "cell_target.h"
#include "commands.h"
#include "pkm/runtime/node_loop.h"
#include "pkm/scenarios/graph.h"
#include "pkm/scenarios/text_proto.h"

namespace pkmctl {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

struct Child {
  std::string name;                // the node, or the process hosting several (graph `process`)
  std::vector<std::string> nodes;  // the nodes it runs
  pid_t pid = -1;
  int status = -1;  // exit code, or 128 + signal
  bool done = false;
};

pid_t spawn(const fs::path& exe, const std::vector<std::string>& args, const fs::path& out,
            const fs::path& err) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  setpgid(0, 0);  // its own process group: Ctrl-C reaches pkmctl, which stops the nodes in order
  const int o = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int e = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  dup2(o, 1);
  dup2(e, 2);
  std::vector<char*> argv;
  std::string exe_s = exe.string();
  argv.push_back(exe_s.data());
  std::vector<std::string> copy = args;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  execv(exe_s.c_str(), argv.data());
  std::fprintf(stderr, "cannot start %s: %s\n", exe_s.c_str(), std::strerror(errno));
  _exit(127);
}

void reap(std::vector<Child>& children) {
  for (auto& c : children) {
    if (c.done) continue;
    int status = 0;
    if (waitpid(c.pid, &status, WNOHANG) == c.pid) {
      c.done = true;
      c.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
  }
}

bool all_done(const std::vector<Child>& children) {
  for (const auto& c : children)
    if (!c.done) return false;
  return true;
}

void stop_all(std::vector<Child>& children, std::chrono::milliseconds grace) {
  for (auto& c : children)
    if (!c.done) kill(c.pid, SIGTERM);
  const auto until = std::chrono::steady_clock::now() + grace;
  while (!all_done(children) && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(10ms);
    reap(children);
  }
  for (auto& c : children)
    if (!c.done) kill(c.pid, SIGKILL);
  while (!all_done(children)) {
    std::this_thread::sleep_for(10ms);
    reap(children);
  }
}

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

// End-to-end latency (plant: state k published → command k received) from the plant's record.
struct Latency {
  std::size_t count = 0;
  double median = 0, p99 = 0, p999 = 0, max = 0;  // µs
  std::string json() const {
    if (!count) return "null";
    char b[200];
    std::snprintf(b, sizeof b,
                  "{\"count\": %zu, \"median\": %.1f, \"p99\": %.1f, \"p99_9\": %.1f, "
                  "\"max\": %.1f}",
                  count, median, p99, p999, max);
    return b;
  }
  std::string text() const {
    if (!count) return "(no record)";
    char b[200];
    std::snprintf(b, sizeof b, "median %.0f µs, p99 %.0f µs, p99.9 %.0f µs, max %.0f µs (%zu)",
                  median, p99, p999, max, count);
    return b;
  }
};

Latency latency_percentiles(const fs::path& csv) {
  std::ifstream in(csv);
  std::vector<double> us;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] < '0' || line[0] > '9') continue;  // the header
    const auto a = line.find(','), b = line.find(',', a + 1), c = line.find(',', b + 1);
    if (a == std::string::npos || b == std::string::npos) continue;
    const double ns = std::atof(line.substr(b + 1, c - b - 1).c_str());
    if (ns >= 0) us.push_back(ns / 1e3);
  }
  Latency l;
  if (us.empty()) return l;
  std::sort(us.begin(), us.end());
  auto at = [&](double q) {
    return us[std::min(us.size() - 1, static_cast<std::size_t>(q * us.size()))];
  };
  l.count = us.size();
  l.median = at(0.5);
  l.p99 = at(0.99);
  l.p999 = at(0.999);
  l.max = us.back();
  return l;
}

// What to start on this host: a node alone as its own executable, the nodes of a graph `process`
// as one pkm_process; the plant's process last, so the others are there when it starts (any
// order works). `args`: everything after --graph GRAPH.
struct ProcessToStart {
  std::string name, program;
  std::vector<std::string> nodes, args;
};
std::vector<ProcessToStart> processes_to_start(const pkm::scenarios::Graph& graph,
                                               const std::string& host, const fs::path& run_dir) {
  std::vector<ProcessToStart> out;
  auto record = [&](const pkm::scenarios::GraphNode& n) -> std::string {
    if (n.kind == pkm::config::LOGGER && graph.spec().logger().path().empty())
      return (run_dir / "run.mcap").string();
    if (n.kind == pkm::config::PLANT_SERVER) return (run_dir / "applied_efforts.csv").string();
    return "";
  };
  for (const auto& n : graph.nodes()) {
    if (!(n.host.empty() || n.host == host)) continue;
    const auto* p = graph.process_of(n.name);
    const std::string name = p ? p->name : n.name;
    auto it = std::find_if(out.begin(), out.end(), [&](const auto& s) { return s.name == name; });
    if (it == out.end()) {
      out.push_back({name,
                     p ? "pkm_process" : std::string(pkm::scenarios::to_string(n.kind)),
                     {},
                     p ? std::vector<std::string>{"--process", name}
                       : std::vector<std::string>{"--node", n.name}});
      it = out.end() - 1;
    }
    it->nodes.push_back(n.name);
    if (const auto path = record(n); !path.empty())
      it->args.insert(it->args.end(), {"--record", p ? n.name + "=" + path : path});
  }
  std::stable_partition(out.begin(), out.end(), [&](const ProcessToStart& s) {
    for (const auto& n : s.nodes)
      if (graph.node(n).kind == pkm::config::PLANT_SERVER) return false;
    return true;
  });
  return out;
}

}  // namespace

// Before anything starts: a composed process of this host that pkm_process would refuse (a
// realtime one on Fast DDS) fails the launch, leaving no run folder behind.
void refuse_what_cannot_compose(const pkm::scenarios::Graph& graph, const std::string& host,
                                const fs::path& run_dir, const std::string& graph_file) {
  const bool cyclone = pkm::runtime::resolve_backend(pkm::runtime::DdsBackend::kDefault) ==
                       pkm::runtime::DdsBackend::kCyclone;
  for (const auto& p : graph.processes()) {
    if (!(p.host.empty() || p.host == host)) continue;
    if (const auto why = pkm::deploy::why_not_composed(graph, p, cyclone); !why.empty()) {
      fs::remove_all(run_dir);
      throw pkm::scenarios::ConfigError(graph_file + ": " + why);
    }
  }
}

int launch_command(const std::vector<std::string_view>& args) {
  std::string file, scenario_file, host;
  std::optional<std::string> prefix, mode;
  std::optional<int> domain;
  int controller = 0;
  bool json = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string a(args[i]);
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw pkm::scenarios::ConfigError("option " + a + " needs a value");
      return std::string(args[++i]);
    };
    if (a == "--domain")
      domain = std::stoi(value());
    else if (a == "--prefix")
      prefix = value();
    else if (a == "--scenario")
      scenario_file = value();
    else if (a == "--controller")
      controller = std::stoi(value());
    else if (a == "--host")
      host = value();
    else if (a == "--json")
      json = true;
    else if (a == "--mode")
      mode = value();
    else if (!a.empty() && a[0] != '-' && file.empty())
      file = a;
    else
      throw pkm::scenarios::ConfigError("unexpected argument '" + a +
                                        "' (see pkmctl launch --help)");
  }
  if (file.empty() == scenario_file.empty())
    throw pkm::scenarios::ConfigError(
        "expected a GRAPH file, or --scenario FILE for the default cell (see pkmctl launch "
        "--help)");
  // Fail fast, with file:line:column, before any process starts.
  const auto graph = file.empty() ? pkm::scenarios::Graph::for_scenario(scenario_file, controller)
                                  : pkm::scenarios::Graph::load(file);
  const auto& scenario = graph.scenario();
  const int dds_domain = domain.value_or(graph.domain());
  const std::string dds_prefix = prefix.value_or(graph.prefix());
  // A secure graph's DDS Security documents name its domain and its topics: on another, every
  // participant would be refused.
  if (!graph.spec().dds().security().empty() &&
      (dds_domain != graph.domain() || dds_prefix != graph.prefix()))
    throw pkm::scenarios::ConfigError(
        "--domain/--prefix: the DDS Security documents of this graph (" +
        graph.spec().dds().security() + ") are for domain " + std::to_string(graph.domain()) +
        " and prefix '" + graph.prefix() +
        "': for another, copy the graph, change its dds { } and run pkmctl security init on it");
  if (mode && *mode != "lockstep" && *mode != "realtime")
    throw pkm::scenarios::ConfigError("--mode must be lockstep or realtime, not '" + *mode + "'");
  // This host: the graph's host named by --host or like this machine (a graph with hosts), else
  // this machine; its nodes are those naming it (or none, without hosts).
  const auto* this_host = graph.this_host(host);
  if (this_host) host = this_host->name();
  if (host.empty()) host = pkm::scenarios::machine_name();
  // One cell per domain and prefix on this host: two plants must never fight over the topics.
  // (The host is in the name: hosts simulated as network namespaces share /tmp.)
  const fs::path lock_path =
      fs::temp_directory_path() /
      ("pkm-cell-" + std::to_string(dds_domain) + "-" +
       std::to_string(std::hash<std::string>{}(dds_prefix + "@" + host)) + ".lock");
  const int lock = open(lock_path.c_str(), O_RDWR | O_CREAT, 0644);
  if (lock < 0 || flock(lock, LOCK_EX | LOCK_NB) != 0) {
    std::ifstream holder(lock_path);
    std::string pid;
    std::getline(holder, pid);
    std::fprintf(
        stderr,
        "pkmctl launch: a cell is already running on domain %d with prefix '%s' (pkmctl pid %s); "
        "stop it or choose another --domain/--prefix\n",
        dds_domain, dds_prefix.c_str(), pid.c_str());
    return 2;
  }
  (void)ftruncate(lock, 0);
  const std::string me = std::to_string(getpid()) + "\n";
  (void)write(lock, me.data(), me.size());

  const fs::path dir = node_dir();
  const auto stamp = std::chrono::system_clock::now().time_since_epoch() / 1ms;
  const fs::path run_dir = fs::path("runs") / (graph.name() + "-" + std::to_string(stamp));
  fs::create_directories(run_dir);
  // The effective graph (defaults filled, overrides applied) is what every node reads, and it
  // stays in the run folder next to the recording.
  const fs::path graph_path = fs::absolute(run_dir / "graph.pbtxt");
  {
    std::optional<pkm::config::LoopMode> loop_mode;
    if (mode) loop_mode = *mode == "realtime" ? pkm::config::REALTIME : pkm::config::LOCKSTEP;
    std::ofstream(graph_path) << graph.effective_text(dds_domain, dds_prefix, loop_mode);
  }
  const auto effective = pkm::scenarios::Graph::load(graph_path);
  const bool realtime = effective.realtime();
  refuse_what_cannot_compose(effective, host, run_dir, file.empty() ? scenario_file : file);
  auto specs = processes_to_start(effective, host, run_dir);
  const pkm::scenarios::GraphNode* plant = nullptr;
  for (const auto& n : effective.nodes())
    if (n.kind == pkm::config::PLANT_SERVER && (n.host.empty() || n.host == host)) plant = &n;
  const std::string id = effective.active_controller();
  // pkmctl's own participant watches the nodes' statuses (5 Hz) for progress, not the 1 kHz
  // state: a reader of the state costs the plant a send and this host a wake-up every cycle.
  pkm::runtime::NodeLoop loop;
  loop.handle_shutdown_signals();
  std::vector<Child> children;
  for (const auto& s : specs) {
    std::vector<std::string> a = {"--graph", graph_path.string()};
    a.insert(a.end(), s.args.begin(), s.args.end());
    children.push_back(
        {s.name, s.nodes,
         spawn(dir / s.program, a, run_dir / (s.name + ".out"), run_dir / (s.name + ".log"))});
  }
  CellTarget target;
  target.domain = dds_domain;
  target.prefix = dds_prefix;
  target.host = this_host ? host : "";
  target.dds = pkm::deploy::dds_config(effective, effective.this_host(target.host), "");
  pkm::runtime::Participant participant(target.participant());
  pkm::runtime::Reader<pkm::msg::NodeStatus> statuses(participant, "status",
                                                      pkm::runtime::TopicKind::kStatus);
  pkm::runtime::Reader<pkm::msg::Event> events(participant, "events",
                                               pkm::runtime::TopicKind::kEvent);
  // The plant's account of the run: a typed message, so that a plant on another host reports too.
  pkm::runtime::Reader<pkm::msg::RunResult> results(participant, "result",
                                                    pkm::runtime::TopicKind::kResult);
  std::optional<pkm::msg::RunResult> result;
  // Who drives at the end (a swap or a failover changes it): the supervisor's announcement.
  pkm::runtime::Reader<pkm::msg::ActiveController> actives(participant, "active",
                                                           pkm::runtime::TopicKind::kActive);
  std::optional<pkm::msg::ActiveController> active;
  loop.watch(actives);
  loop.watch(statuses);
  loop.watch(events);
  loop.watch(results);
  const double rate = scenario.rate_hz();
  const int samples =
      static_cast<int>(std::floor(scenario.make_trajectory()->duration_s() * rate + 1e-9)) + 1;
  const auto start = std::chrono::steady_clock::now();
  long long cycle = -1;
  std::map<std::string, pkm::msg::NodeStatus> status;  // latest per node
  std::set<std::string> plants;                        // whose status cycle is the run's progress
  for (const auto& n : effective.nodes_of(pkm::config::PLANT_SERVER)) plants.insert(n.name);
  std::vector<pkm::msg::Event> event_log;
  bool interrupted = false;
  auto last_print = start;
  const bool tty = isatty(2);
  auto take = [&] {
    pkm::msg::NodeStatus ns;
    while (statuses.take(ns)) {
      status[ns.node().c_str()] = ns;
      if (plants.count(ns.node().c_str()) && ns.state() != pkm::msg::NODE_STARTING &&
          ns.state() != pkm::msg::NODE_READY)
        cycle = std::max<long long>(cycle, static_cast<long long>(ns.cycle()));
    }
    for (pkm::msg::RunResult r; results.take(r);) result = r;
    for (pkm::msg::ActiveController a; actives.take(a);) active = a;
    pkm::msg::Event ev;
    while (events.take(ev)) {
      event_log.push_back(ev);
      if (!json)
        std::fprintf(stderr, "%sevent: %s, cycle %llu: %s\n", tty ? "\r" : "", ev.node().c_str(),
                     static_cast<unsigned long long>(ev.cycle()), ev.text().c_str());
    }
  };
  auto misses = [&] {
    unsigned long long total = 0;
    for (const auto& [name, s] : status) total += s.deadline_misses();
    return total;
  };
  auto plant_child = std::find_if(children.begin(), children.end(), [&](const Child& c) {
    return plant && std::count(c.nodes.begin(), c.nodes.end(), plant->name);
  });
  while (true) {
    loop.wait(100ms);
    take();
    (void)loop.drain_events();
    reap(children);
    const auto now = std::chrono::steady_clock::now();
    // Progress: rewritten in place on a terminal, a line every 2 s into a log.
    if (!json && now - last_print > (tty ? 500ms : 2000ms)) {
      const double s = std::chrono::duration<double>(now - start).count();
      std::fprintf(stderr,
                   "%s%s: cycle %lld of %d, %.0f cycles/s, %.1f s simulated in %.1f s, %llu "
                   "deadline misses%s",
                   tty ? "\r" : "", graph.name().c_str(), cycle, samples, cycle / std::max(s, 1e-9),
                   cycle / rate, s, misses(), tty ? "   " : "\n");
      last_print = now;
    }
    if (loop.stopped()) {  // Ctrl-C / SIGTERM: stop every node within 2 s
      interrupted = true;
      stop_all(children, 1500ms);
      break;
    }
    // The plant finished (or failed), or, with the plant on another host, the run is over.
    const bool over = plant_child != children.end() ? plant_child->done
                                                    : (cycle >= samples || all_done(children));
    if (over) {  // the others end with it
      const auto until = std::chrono::steady_clock::now() + 3s;
      while (!all_done(children) && std::chrono::steady_clock::now() < until) {
        std::this_thread::sleep_for(20ms);
        reap(children);
        take();
      }
      stop_all(children, 1s);
      break;
    }
  }
  const auto drain_until = std::chrono::steady_clock::now() + 200ms;  // the final statuses
  while (std::chrono::steady_clock::now() < drain_until) {
    loop.wait(20ms);
    take();
  }
  if (!json && tty) std::fprintf(stderr, "\n");
  std::string summary = "null";  // no result: the plant died before its end
  if (result) {                  // as the plant prints it (one format: plant_server's result_line)
    summary = pkm::plant_server::result_line(
        {static_cast<int>(result->samples()), result->rmse_translation_mm(),
         result->rmse_rotation_deg(), result->rmse_joint(), result->missed_commands(),
         result->clock_slips(), result->slipped_ms(), result->fault()});
    while (!summary.empty() && summary.back() == '\n') summary.pop_back();
  }
  const auto latency = latency_percentiles(run_dir / "applied_efforts.csv");
  // How the run ended: a stop (trip, watchdog, operator) that no reset cleared is the run's end,
  // whatever the exit codes say (a supervisor that stopped the robot exits 0).
  const pkm::msg::Event* final_stop = nullptr;
  for (const auto& e : event_log) {
    if (e.stop() != pkm::msg::STOP_NONE && !final_stop) final_stop = &e;
    if (e.stop() == pkm::msg::STOP_NONE && e.reason() == pkm::msg::REASON_NONE &&
        std::string_view(e.text().c_str()).starts_with("reset by ") &&
        std::string_view(e.text().c_str()).find(": running") != std::string_view::npos)
      final_stop = nullptr;  // reset, and its resume cycle reached: running again
  }
  bool ok = !interrupted && !final_stop;
  for (const auto& c : children) ok = ok && c.status == 0;
  auto stop_category = [](pkm::msg::StopCategory c) {
    return c == pkm::msg::STOP_CAT0 ? 0 : c == pkm::msg::STOP_CAT1 ? 1 : 2;
  };
  // The controller driving at the end, and since when and why ("" when it is the graph's own).
  const std::string final_active = active ? active->controller_id().c_str() : id;
  const char* change = !active                                         ? ""
                       : active->reason() == pkm::msg::REASON_FAILOVER ? "failover"
                       : active->reason() == pkm::msg::REASON_SWAP     ? "swap"
                                                                       : "";
  auto node_status = [&](const std::string& name) -> const pkm::msg::NodeStatus* {
    const auto it = status.find(name);
    return it == status.end() ? nullptr : &it->second;
  };
  if (json) {
    std::printf(
        "{\"graph\": \"%s\", \"scenario\": \"%s\", \"mode\": \"%s\", \"run_dir\": \"%s\", "
        "\"interrupted\": %s, \"ok\": %s, \"nodes\": [",
        graph.name().c_str(), scenario.spec().name().c_str(), realtime ? "realtime" : "lockstep",
        run_dir.c_str(), interrupted ? "true" : "false", ok ? "true" : "false");
    const char* sep = "";
    for (const auto& c : children)
      for (const auto& n : c.nodes) {  // a composed process's nodes share its exit code
        const auto* s = node_status(n);
        std::printf(
            "%s{\"node\": \"%s\", \"exit\": %d, \"state\": \"%s\", \"cycles\": %llu, "
            "\"deadline_misses\": %llu, \"events\": %llu, \"process\": \"%s\"}",
            sep, n.c_str(), c.status, s ? state_name(s->state()) : "unknown",
            s ? (unsigned long long)s->cycle() : 0ull,
            s ? (unsigned long long)s->deadline_misses() : 0ull,
            s ? (unsigned long long)s->events() : 0ull, c.name.c_str());
        sep = ", ";
      }
    std::printf("], \"events\": [");
    for (std::size_t i = 0; i < event_log.size(); ++i)
      std::printf(
          "%s{\"node\": \"%s\", \"cycle\": %llu, \"reason\": %d, \"stop\": %d, "
          "\"text\": \"%s\"}",
          i ? ", " : "", event_log[i].node().c_str(),
          static_cast<unsigned long long>(event_log[i].cycle()),
          static_cast<int>(event_log[i].reason()), static_cast<int>(event_log[i].stop()),
          event_log[i].text().c_str());
    std::printf("], \"active\": {\"controller\": \"%s\", \"since\": %llu, \"by\": \"%s\"}",
                final_active.c_str(),
                active && *change ? static_cast<unsigned long long>(active->seq()) : 0ull,
                *change ? change : "graph");
    std::printf(", \"stop\": ");
    if (final_stop)
      std::printf(
          "{\"node\": \"%s\", \"cycle\": %llu, \"seq\": %llu, \"reason\": %d, "
          "\"category\": %d, \"text\": \"%s\"}",
          final_stop->node().c_str(), static_cast<unsigned long long>(final_stop->cycle()),
          static_cast<unsigned long long>(final_stop->seq()),
          static_cast<int>(final_stop->reason()), stop_category(final_stop->stop()),
          final_stop->text().c_str());
    else
      std::printf("null");
    std::printf(", \"latency_us\": %s, \"plant\": %s}\n", latency.json().c_str(), summary.c_str());
  } else {
    std::printf("cell %s (%s, %s, active controller %s): %s\n", graph.name().c_str(),
                scenario.spec().robot().c_str(), realtime ? "realtime" : "lockstep", id.c_str(),
                interrupted  ? "interrupted"
                : final_stop ? "STOPPED"
                             : "finished");
    if (*change)
      std::printf("  active at the end: %s (%s at cycle %llu)\n", final_active.c_str(), change,
                  static_cast<unsigned long long>(active->seq()));
    if (final_stop)
      std::printf("  stopped: category %d by %s at cycle %llu: %s\n",
                  stop_category(final_stop->stop()), final_stop->node().c_str(),
                  static_cast<unsigned long long>(final_stop->seq()), final_stop->text().c_str());
    std::printf("  %-14s %5s  %-9s %8s %9s %7s\n", "node", "exit", "state", "cycles", "deadline",
                "events");
    for (const auto& c : children)
      for (const auto& n : c.nodes) {
        const auto* s = node_status(n);
        std::printf("  %-14s %5d  %-9s %8llu %9llu %7llu%s\n", n.c_str(), c.status,
                    s ? state_name(s->state()) : "unknown",
                    s ? (unsigned long long)s->cycle() : 0ull,
                    s ? (unsigned long long)s->deadline_misses() : 0ull,
                    s ? (unsigned long long)s->events() : 0ull,
                    c.name == n ? "" : ("  (in process " + c.name + ")").c_str());
      }
    for (const auto& e : event_log)
      std::printf("  event: %s, cycle %llu: %s\n", e.node().c_str(),
                  static_cast<unsigned long long>(e.cycle()), e.text().c_str());
    std::printf("  plant: %s\n  state→command latency: %s\n  logs: %s\n", summary.c_str(),
                latency.text().c_str(), run_dir.c_str());
  }
  close(lock);
  return ok ? 0 : 1;
}

}  // namespace pkmctl
