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

#include "cell_target.h"
#include "commands.h"
#include "launch_report.h"
#include "pkm/config/text_proto.h"
#include "pkm/report/report.h"
#include "pkm/runtime/node_loop.h"
#include "pkm/scenarios/graph.h"
#include "run_folder.h"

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

// What to start on this host: a node alone as its own executable, the nodes of a graph `process`
// as one pkm-process; the plant's process last, so the others are there when it starts (any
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
                     p ? pkm::scenarios::kProcessProgram : pkm::scenarios::program_name(n.kind),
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

// Before anything starts: a composed process of this host that pkm-process would refuse (a
// realtime one on Fast DDS) fails the launch, leaving no run folder behind.
void refuse_what_cannot_compose(const pkm::scenarios::Graph& graph, const std::string& host,
                                const fs::path& run_dir, const std::string& graph_file) {
  const bool cyclone = pkm::runtime::resolve_backend(pkm::runtime::DdsBackend::kDefault) ==
                       pkm::runtime::DdsBackend::kCyclone;
  for (const auto& p : graph.processes()) {
    if (!(p.host.empty() || p.host == host)) continue;
    if (const auto why = pkm::deploy::why_not_composed(graph, p, cyclone); !why.empty()) {
      fs::remove_all(run_dir);
      throw pkm::config::ConfigError(graph_file + ": " + why);
    }
  }
}

struct LaunchOptions {
  std::string file, scenario_file, host;
  std::optional<std::string> prefix, mode;
  std::optional<int> domain;
  int controller = 0;
  bool json = false;
  bool report = true;  // the run's page (pkmctl report), from its recording
};

LaunchOptions parse_launch_options(const std::vector<std::string_view>& args) {
  LaunchOptions o;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string a(args[i]);
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw pkm::config::ConfigError("option " + a + " needs a value");
      return std::string(args[++i]);
    };
    if (a == "--domain")
      o.domain = std::stoi(value());
    else if (a == "--prefix")
      o.prefix = value();
    else if (a == "--scenario")
      o.scenario_file = value();
    else if (a == "--controller")
      o.controller = std::stoi(value());
    else if (a == "--host")
      o.host = value();
    else if (a == "--json")
      o.json = true;
    else if (a == "--no-report")
      o.report = false;
    else if (a == "--mode")
      o.mode = value();
    else if (!a.empty() && a[0] != '-' && o.file.empty())
      o.file = a;
    else
      throw pkm::config::ConfigError("unexpected argument '" + a + "' (see pkmctl launch --help)");
  }
  if (o.file.empty() == o.scenario_file.empty())
    throw pkm::config::ConfigError(
        "expected a GRAPH file, or --scenario FILE for the default cell (see pkmctl launch "
        "--help)");
  if (o.mode && *o.mode != "lockstep" && *o.mode != "realtime")
    throw pkm::config::ConfigError("--mode must be lockstep or realtime, not '" + *o.mode + "'");
  return o;
}

// The graph as asked for, where it runs: its DDS domain and prefix (the options override the
// graph's), and this host (the graph's host named by --host or like this machine, else this
// machine; its nodes are those naming it, or every node of a graph without hosts).
struct LaunchPlan {
  pkm::scenarios::Graph graph;
  int domain = 0;
  std::string prefix, host;
  bool graph_host = false;  // the host is one of the graph's
};

LaunchPlan plan_launch(const LaunchOptions& o) {
  // Fail fast, with file:line:column, before any process starts.
  LaunchPlan p{o.file.empty() ? pkm::scenarios::Graph::for_scenario(o.scenario_file, o.controller)
                              : pkm::scenarios::Graph::load(o.file),
               0, "", "", false};
  const auto& g = p.graph;
  p.domain = o.domain.value_or(g.domain());
  p.prefix = o.prefix.value_or(g.prefix());
  // A secure graph's DDS Security documents name its domain and its topics: on another, every
  // participant would be refused.
  if (!g.spec().dds().security().empty() && (p.domain != g.domain() || p.prefix != g.prefix()))
    throw pkm::config::ConfigError(
        "--domain/--prefix: the DDS Security documents of this graph (" +
        g.spec().dds().security() + ") are for domain " + std::to_string(g.domain()) +
        " and prefix '" + g.prefix() +
        "': for another, copy the graph, change its dds { } and run pkmctl security init on it");
  const auto* this_host = g.this_host(o.host);
  p.graph_host = this_host != nullptr;
  p.host = this_host ? this_host->name() : o.host;
  if (p.host.empty()) p.host = pkm::scenarios::machine_name();
  return p;
}

// One cell per domain and prefix on this host: two plants must never fight over the topics.
// (The host is in the name: hosts simulated as network namespaces share /tmp.) Held while the
// object lives; `holder` names the pkmctl that has it when it is not ours.
class CellLock {
 public:
  CellLock(int domain, const std::string& prefix, const std::string& host) {
    const fs::path path = fs::temp_directory_path() /
                          ("pkm-cell-" + std::to_string(domain) + "-" +
                           std::to_string(std::hash<std::string>{}(prefix + "@" + host)) + ".lock");
    fd_ = open(path.c_str(), O_RDWR | O_CREAT, 0644);
    if (fd_ < 0 || flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      std::ifstream in(path);
      std::getline(in, holder);
      if (fd_ >= 0) close(fd_);
      fd_ = -1;
      return;
    }
    (void)ftruncate(fd_, 0);
    const std::string me = std::to_string(getpid()) + "\n";
    (void)write(fd_, me.data(), me.size());
  }
  ~CellLock() {
    if (fd_ >= 0) close(fd_);
  }
  CellLock(const CellLock&) = delete;
  CellLock& operator=(const CellLock&) = delete;
  bool held() const { return fd_ >= 0; }
  std::string holder;

 private:
  int fd_ = -1;
};

// The run's folder: the effective graph (defaults filled, overrides applied) is what every node
// reads, and it stays there next to the recording and the logs.
fs::path make_run_folder(const LaunchPlan& p, const std::optional<std::string>& mode) {
  const fs::path run_dir = claim_run_folder(
      "runs", p.graph.name(), std::chrono::system_clock::now().time_since_epoch() / 1ms);
  std::optional<pkm::config::LoopMode> loop_mode;
  if (mode) loop_mode = *mode == "realtime" ? pkm::config::REALTIME : pkm::config::LOCKSTEP;
  std::ofstream(run_dir / "graph.pbtxt") << p.graph.effective_text(p.domain, p.prefix, loop_mode);
  return run_dir;
}

// What pkmctl watches of a running cell: every node's status (5 Hz: the run's progress is the
// plant's), the events, the plant's result and who drives — not the 1 kHz state (a reader of it
// costs the plant a send and this host a wake-up every cycle).
class RunWatch {
 public:
  /// `loop` handles the shutdown signals already: the participant's threads, made here, must
  /// inherit them blocked (else SIGINT kills pkmctl in one of them instead of stopping the run).
  RunWatch(pkm::runtime::NodeLoop& node_loop, const pkm::runtime::ParticipantConfig& config,
           const pkm::scenarios::Graph& graph, bool print_events)
      : loop(node_loop),
        participant_(config),
        statuses_(participant_, "status", pkm::runtime::TopicKind::kStatus),
        events_(participant_, "events", pkm::runtime::TopicKind::kEvent),
        results_(participant_, "result", pkm::runtime::TopicKind::kResult),
        actives_(participant_, "active", pkm::runtime::TopicKind::kActive),
        print_events_(print_events) {
    for (const auto& n : graph.nodes_of(pkm::config::PLANT_SERVER)) plants_.insert(n.name);
    loop.watch(statuses_), loop.watch(events_), loop.watch(results_), loop.watch(actives_);
  }
  void take() {
    for (pkm::msg::NodeStatus s; statuses_.take(s);) {
      status[s.node().c_str()] = s;
      if (plants_.count(s.node().c_str()) && s.state() != pkm::msg::NODE_STARTING &&
          s.state() != pkm::msg::NODE_READY)
        cycle = std::max<long long>(cycle, static_cast<long long>(s.cycle()));
    }
    for (pkm::msg::RunResult r; results_.take(r);) result = r;
    for (pkm::msg::ActiveController a; actives_.take(a);) active = a;
    for (pkm::msg::Event e; events_.take(e);) {
      events.push_back(e);
      if (print_events_)
        std::fprintf(stderr, "%sevent: %s, cycle %llu: %s\n", isatty(2) ? "\r" : "",
                     e.node().c_str(), static_cast<unsigned long long>(e.cycle()),
                     e.text().c_str());
    }
  }
  unsigned long long deadline_misses() const {
    unsigned long long total = 0;
    for (const auto& [name, s] : status) total += s.deadline_misses();
    return total;
  }
  pkm::runtime::NodeLoop& loop;
  long long cycle = -1;
  std::map<std::string, pkm::msg::NodeStatus> status;  // the newest per node
  std::vector<pkm::msg::Event> events;
  std::optional<pkm::msg::RunResult> result;
  std::optional<pkm::msg::ActiveController> active;

 private:
  pkm::runtime::Participant participant_;
  pkm::runtime::Reader<pkm::msg::NodeStatus> statuses_;
  pkm::runtime::Reader<pkm::msg::Event> events_;
  pkm::runtime::Reader<pkm::msg::RunResult> results_;
  pkm::runtime::Reader<pkm::msg::ActiveController> actives_;
  std::set<std::string> plants_;
  bool print_events_;
};

// Ctrl-C/SIGTERM of the launch: the processes of the drive loop (the plant's and the
// supervisor's) first — each brings the robot to rest, a category 1 stop on record, and ends
// (runtime::NodeLoop::kShutdownGrace at most) — then the others, so that the logger records the
// stop. The events keep coming in meanwhile.
void stop_in_order(RunWatch& w, std::vector<Child>& children, const pkm::scenarios::Graph& graph) {
  std::set<std::string> loop_nodes;
  for (auto kind : {pkm::config::PLANT_SERVER, pkm::config::SUPERVISOR})
    for (const auto& n : graph.nodes_of(kind)) loop_nodes.insert(n.name);
  std::vector<Child*> drive_loop;
  for (auto& c : children)
    for (const auto& n : c.nodes)
      if (loop_nodes.count(n) && !c.done) {
        kill(c.pid, SIGTERM);
        drive_loop.push_back(&c);
        break;
      }
  const auto until = std::chrono::steady_clock::now() + pkm::runtime::NodeLoop::kShutdownGrace + 3s;
  auto loop_done = [&] {
    return std::all_of(drive_loop.begin(), drive_loop.end(),
                       [](const Child* c) { return c->done; });
  };
  while (!loop_done() && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(20ms);
    reap(children);
    w.take();
  }
  std::this_thread::sleep_for(200ms);  // the last events on their way to us and the logger
  w.take();
  stop_all(children, 1500ms);
}

// Progress until the run is over — the plant's process ended (or, with the plant on another
// host, its last cycle came or every process ended) — or Ctrl-C/SIGTERM (stop_in_order).
// Returns whether it was interrupted.
bool watch_until_over(RunWatch& w, std::vector<Child>& children, const std::string& plant,
                      const pkm::scenarios::Graph& graph, bool quiet) {
  const double rate = graph.scenario().rate_hz();
  const long long samples = graph.scenario().samples();
  const std::string of = graph.scenario().open_ended()
                             ? std::string(" (open-ended: Ctrl-C brings it to rest and ends it)")
                             : " of " + std::to_string(samples);
  const auto plant_child = std::find_if(children.begin(), children.end(), [&](const Child& c) {
    return std::count(c.nodes.begin(), c.nodes.end(), plant) > 0;
  });
  const auto start = std::chrono::steady_clock::now();
  auto last_print = start;
  const bool tty = isatty(2);
  while (true) {
    w.loop.wait(100ms);
    w.take();
    (void)w.loop.drain_events();
    reap(children);
    const auto now = std::chrono::steady_clock::now();
    if (!quiet && now - last_print > (tty ? 500ms : 2000ms)) {  // in place on a terminal
      const double s = std::chrono::duration<double>(now - start).count();
      std::fprintf(stderr,
                   "%s%s: cycle %lld%s, %.0f cycles/s, %.1f s simulated in %.1f s, %llu "
                   "deadline misses%s",
                   tty ? "\r" : "", graph.name().c_str(), w.cycle, of.c_str(),
                   w.cycle / std::max(s, 1e-9), w.cycle / rate, s, w.deadline_misses(),
                   tty ? "   " : "\n");
      last_print = now;
    }
    if (w.loop.stopped()) {
      stop_in_order(w, children, graph);
      return true;
    }
    if (plant_child != children.end() ? plant_child->done
                                      : (w.cycle >= samples || all_done(children))) {
      const auto until = std::chrono::steady_clock::now() + 3s;  // the others end with it
      while (!all_done(children) && std::chrono::steady_clock::now() < until) {
        std::this_thread::sleep_for(20ms);
        reap(children);
        w.take();
      }
      stop_all(children, 1s);
      return false;
    }
  }
}

// `graph` as asked for (its name), `realtime` as it runs (--mode).
RunReport make_report(RunWatch& w, const std::vector<Child>& children,
                      const pkm::scenarios::Graph& graph, bool realtime, const fs::path& run_dir,
                      bool interrupted) {
  RunReport r;
  r.graph = graph.name();
  r.scenario = graph.scenario().spec().name();
  r.robot = graph.scenario().robot_name();
  r.run_dir = run_dir.string();
  r.controller = graph.active_controller();
  r.realtime = realtime;
  r.interrupted = interrupted;
  r.open_ended = graph.scenario().open_ended();
  for (const auto& c : children)
    for (const auto& n : c.nodes) {  // a composed process's nodes share its exit code
      const auto it = w.status.find(n);
      r.nodes.push_back(
          {n, c.name, c.status, it == w.status.end() ? std::nullopt : std::optional(it->second)});
    }
  // In the order they were raised: each node publishes its events from a reporter thread, so
  // two nodes' events may arrive in the other order.
  r.events = w.events;
  std::stable_sort(r.events.begin(), r.events.end(),
                   [](const auto& a, const auto& b) { return a.stamp_ns() < b.stamp_ns(); });
  r.result = w.result;
  r.active = w.active;
  return r;
}

// The run's report beside its recording, when this host's logger made one (another host's
// logger: `pkmctl report` there). A report that cannot be made does not change what the run did.
void add_report(RunReport& r, const fs::path& run_dir) {
  if (!fs::exists(run_dir / "run.mcap") && !fs::exists(run_dir / "run_0000.mcap")) return;
  try {
    const auto dir = fs::absolute(run_dir);
    r.report_page =
        pkm::report::write_report({pkm::report::load_run(dir)}, dir / "report").string();
  } catch (const std::exception& e) {
    r.report_error = e.what();
  }
}

}  // namespace

int launch_command(const std::vector<std::string_view>& args) {
  const auto options = parse_launch_options(args);
  const auto plan = plan_launch(options);
  // Ctrl-C and SIGTERM stop the run (every process within 2 s), from here on in every thread.
  pkm::runtime::NodeLoop loop;
  loop.handle_shutdown_signals();
  CellLock lock(plan.domain, plan.prefix, plan.host);
  if (!lock.held()) {
    std::fprintf(stderr,
                 "pkmctl launch: a cell is already running on domain %d with prefix '%s' (pkmctl "
                 "pid %s); stop it or choose another --domain/--prefix\n",
                 plan.domain, plan.prefix.c_str(), lock.holder.c_str());
    return 2;
  }
  const fs::path run_dir = make_run_folder(plan, options.mode);
  const fs::path graph_path = fs::absolute(run_dir / "graph.pbtxt");
  const auto effective = pkm::scenarios::Graph::load(graph_path);
  refuse_what_cannot_compose(effective, plan.host, run_dir,
                             options.file.empty() ? options.scenario_file : options.file);
  std::string plant;
  for (const auto& n : effective.nodes_of(pkm::config::PLANT_SERVER))
    if (n.host.empty() || n.host == plan.host) plant = n.name;
  std::vector<Child> children;
  for (const auto& s : processes_to_start(effective, plan.host, run_dir)) {
    std::vector<std::string> a = {"--graph", graph_path.string()};
    a.insert(a.end(), s.args.begin(), s.args.end());
    children.push_back({s.name, s.nodes,
                        spawn(node_dir() / s.program, a, run_dir / (s.name + ".out"),
                              run_dir / (s.name + ".log"))});
  }
  CellTarget target;
  target.domain = plan.domain;
  target.prefix = plan.prefix;
  target.host = plan.graph_host ? plan.host : "";
  target.dds = pkm::deploy::dds_config(effective, effective.this_host(target.host), "");
  RunWatch watch(loop, target.participant(), effective, !options.json);
  const bool interrupted = watch_until_over(watch, children, plant, plan.graph, options.json);
  for (const auto until = std::chrono::steady_clock::now() + 200ms;  // the final statuses
       std::chrono::steady_clock::now() < until;)
    watch.loop.wait(20ms), watch.take();
  if (!options.json && isatty(2)) std::fprintf(stderr, "\n");
  auto report =
      make_report(watch, children, plan.graph, effective.realtime(), run_dir, interrupted);
  if (options.report) add_report(report, run_dir);
  if (options.json)
    std::printf("%s\n", to_json(report).dump(2).c_str());
  else
    print_text(report, stdout);
  return ok(report) ? 0 : 1;
}

}  // namespace pkmctl
