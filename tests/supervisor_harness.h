#pragma once
// The supervisor's process-level tests: one cell (every node a real process, the controller
// possibly injecting a fault), the logger's recorded events, the plant's record, pkmctl.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <sstream>

#include <gtest/gtest.h>

#include <pkm/msg/pkm_msgs.h>

#include "cell_harness.h"
#include "pkm/recording/mcap.h"
#include "pkm/robots/catalogue.h"
#include "pkm/runtime/endpoint.h"
#include "pkm/runtime/message_traits.h"
#include "pkm/runtime/node_loop.h"
#include "pkm/runtime/participant.h"
#include "pkm/scenarios/graph.h"

namespace pkm::cell::testing {

namespace msg = pkm::msg;

inline constexpr int kTorqueOff = 2;  // msg::MODE_TORQUE_OFF in the record's mode column

// Every message of the recording's topic `*/<topic>` that decodes as Msg, in recorded order.
template <class Msg>
std::vector<Msg> recorded(const std::string& mcap, const std::string& topic) {
  std::vector<Msg> out;
  const auto c = pkm::recording::read_mcap(mcap);
  for (const auto& m : c.messages) {
    if (!c.channels.at(m.channel_id).topic.ends_with("/" + topic)) continue;
    Msg e;
    if (pkm::runtime::deserialize(m.data.data(), m.data.size(), e)) out.push_back(e);
  }
  return out;
}

// In the order they were raised (their stamps): each node publishes its events from a reporter
// thread (cell::EventQueue), so two nodes' events may reach the logger in the other order.
inline std::vector<msg::Event> recorded_events(const std::string& mcap) {
  auto events = recorded<msg::Event>(mcap, "events");
  std::stable_sort(events.begin(), events.end(), [](const msg::Event& a, const msg::Event& b) {
    return a.stamp_ns() < b.stamp_ns();
  });
  return events;
}

inline std::optional<msg::Event> find_event(const std::vector<msg::Event>& events,
                                            msg::EventReason reason) {
  for (const auto& e : events)
    if (e.reason() == reason) return e;
  return std::nullopt;
}

inline std::string describe(const std::vector<msg::Event>& events) {
  std::string s;
  for (const auto& e : events)
    s += std::string(e.node().c_str()) + " cycle " + std::to_string(e.cycle()) + " seq " +
         std::to_string(e.seq()) + ": " + e.text().c_str() + "\n";
  return s;
}

// The nodes of one graph, each a real process; the controller node's `inject` text, if any.
struct Cell {
  std::string dir, graph, scenario;
  pkm::robots::ParallelRobot robot;
  int n, m;
  double dt;
  std::vector<Process> nodes;
  std::optional<Process> controller;
  std::optional<Process> late_trajectory;  ///< start(delay): the trajectory started last

  /// A multi-host cell: the prefix that runs a node program on its host (NetnsHosts::exec), and
  /// the host pkmctl runs on with its prefix (the graph's host sections are in `extra`,
  /// `placement` maps each program to its host).
  std::function<std::string(const std::string& program)> on_host;
  std::string pkmctl_host, pkmctl_prefix;

  /// `loop_cpu` ≥ 0: the loop's nodes (controller, supervisor, plant_server) pinned to it.
  /// `composed`: the loop (plant_server, supervisor, controller) is one process, `drive_loop`
  /// (pkm_process; its log drive_loop.log holds the three nodes' lines); `inline_controllers`:
  /// the controller's cycle in the plant's thread.
  bool composed = false, inline_controllers = false;

  Cell(const std::string& name, const std::string& scenario_file, const std::string& extra,
       const std::string& inject = {}, int slot = 0, int loop_cpu = -1,
       const std::map<std::string, std::string>& placement = {}, bool compose_loop = false,
       bool inline_loop = false)
      : dir(test_dir(name)),
        scenario(scenario_file),
        robot(pkm::robots::make_robot(robot_of(scenario_file))),
        n(robot.num_actuators()),
        m(robot.num_dof()),
        dt(0),
        composed(compose_loop),
        inline_controllers(inline_loop) {
    const std::string cpu = loop_cpu >= 0 ? " cpu: " + std::to_string(loop_cpu) : "";
    auto host = [&](const std::string& program) {
      const auto it = placement.find(program);
      return it == placement.end() ? std::string() : " host: \"" + it->second + "\"";
    };
    const std::string nodes_text =
        "node { name: \"trajectory\" kind: TRAJECTORY" + host("trajectory") +
        " }\n"
        "node { name: \"controller\" kind: CONTROLLER " +
        (inject.empty() ? std::string() : "inject { " + inject + " }") + cpu + host("controller") +
        " }\n"
        "node { name: \"supervisor\" kind: SUPERVISOR" +
        cpu + host("supervisor") +
        " }\n"
        "node { name: \"logger\" kind: LOGGER" +
        host("logger") +
        " }\n"
        "node { name: \"plant_server\" kind: PLANT_SERVER" +
        cpu + host("plant_server") + " }\n";
    const std::string process =
        composed ? "process { name: \"drive_loop\" node: [\"plant_server\", \"supervisor\", "
                   "\"controller\"]" +
                       std::string(inline_controllers ? " inline_controllers: true" : "") + " }\n"
                 : "";
    graph = write_graph(dir, scenario_file, private_domain(slot), name + "/",
                        nodes_text + process + extra);
  }
  static std::string robot_of(const std::string& scenario_file) {
    const std::string text = read_text(scenario_file);
    const auto at = text.find("robot: \"") + 8;
    return text.substr(at, text.find('"', at) - at);
  }
  std::string node(const std::string& program, const std::string& extra = {}) const {
    return (on_host ? on_host(program) : std::string()) + cell::testing::program(program) +
           " --graph " + graph + " --node " + program + extra;
  }
  /// Starts every node; the trajectory `trajectory_delay_ms` after the others when > 0 (nodes on
  /// several hosts start in any order).
  void start(int trajectory_delay_ms = 0) {
    if (composed) return start_composed();
    controller.emplace(node("controller"), dir + "/controller.log");
    if (trajectory_delay_ms <= 0) nodes.emplace_back(node("trajectory"), dir + "/trajectory.log");
    nodes.emplace_back(node("supervisor"), dir + "/supervisor.log");
    nodes.emplace_back(node("logger", " --record " + dir + "/run.mcap"), dir + "/logger.log");
    nodes.emplace_back(node("plant_server", " --record " + dir + "/plant.csv"),
                       dir + "/plant_server.log");
    if (trajectory_delay_ms > 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(trajectory_delay_ms));
      late_trajectory.emplace(node("trajectory"), dir + "/trajectory.log");
    }
  }
  /// The composed layout: the trajectory and the logger alone, then the drive loop's process
  /// (last: finish() waits for the plant's process).
  void start_composed() {
    nodes.emplace_back(node("trajectory"), dir + "/trajectory.log");
    nodes.emplace_back(node("logger", " --record " + dir + "/run.mcap"), dir + "/logger.log");
    nodes.emplace_back(program("pkm_process") + " --graph " + graph +
                           " --process drive_loop --record plant_server=" + dir + "/plant.csv",
                       dir + "/drive_loop.log");
  }
  /// Waits for the plant (at most `timeout_s`), then the others; kills whatever is left.
  int finish(double timeout_s) {
    auto& plant = nodes.back();
    const auto until = std::chrono::steady_clock::now() +
                       std::chrono::milliseconds(static_cast<int>(timeout_s * 1e3));
    int status = -1;
    while (std::chrono::steady_clock::now() < until) {
      int s = 0;
      if (waitpid(plant.pid, &s, WNOHANG) == plant.pid) {
        status = WIFEXITED(s) ? WEXITSTATUS(s) : 128 + WTERMSIG(s);
        plant.status = status;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    // The others end with the plant (a frozen one once continued); a recorder may lag behind
    // on a loaded host: up to 5 s before whatever is left is killed.
    for (auto* p : all()) p->signal(SIGCONT);
    const auto grace = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    for (auto* p : all()) {
      while (std::chrono::steady_clock::now() < grace) {
        int s = 0;
        if (p->status >= 0 || waitpid(p->pid, &s, WNOHANG) == p->pid) {
          if (p->status < 0) p->status = WIFEXITED(s) ? WEXITSTATUS(s) : 128 + WTERMSIG(s);
          break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      if (p->status < 0) {
        kill(-p->pid, SIGKILL);
        p->wait();
      }
    }
    return status;
  }
  std::vector<Process*> all() {
    std::vector<Process*> v;
    for (auto& p : nodes) v.push_back(&p);
    if (controller) v.push_back(&*controller);
    if (late_trajectory) v.push_back(&*late_trajectory);
    return v;
  }
  std::vector<Row> rows() const { return read_record(dir + "/plant.csv", n, m); }
  std::vector<msg::Event> events() const { return recorded_events(dir + "/run.mcap"); }
  /// Every effort the supervisor did not forward, as the logger recorded it.
  std::vector<msg::Rejection> rejections() const {
    return recorded<msg::Rejection>(dir + "/run.mcap", "rejections");
  }
  /// The text of node `name`'s log.
  std::string log_of(const std::string& name) const {
    const bool in_loop = name == "plant_server" || name == "supervisor" || name == "controller";
    return read_text(dir + "/" + (composed && in_loop ? "drive_loop" : name) + ".log");
  }
  std::string logs() const {
    if (composed) return "drive_loop:\n" + read_text(dir + "/drive_loop.log");
    return "supervisor:\n" + read_text(dir + "/supervisor.log") + "plant:\n" +
           read_text(dir + "/plant_server.log");
  }
};

// No commanded and no applied effort beyond `limit` at any cycle.
inline void expect_within(const std::vector<Row>& rows, const pkm::JointVector& limit) {
  double worst = 0;
  for (const auto& r : rows)
    for (int i = 0; i < limit.size(); ++i) {
      worst = std::max(worst, std::abs(r.commanded[i]) / limit[i]);
      worst = std::max(worst, std::abs(r.applied[i]) / limit[i]);
      ASSERT_TRUE(std::isfinite(r.commanded[i])) << "cycle " << r.k;
    }
  std::printf("[figure] largest commanded/applied effort: %.3f of the limit\n", worst);
  EXPECT_LE(worst, 1.0 + 1e-12);
}

// Platform speed from the record's poses (translation axes), m/s.
inline double speed(const std::vector<Row>& rows, std::size_t k, double dt, int axes) {
  double s = 0;
  for (int a = 0; a < axes; ++a) s += std::pow((rows[k].X[a] - rows[k - 1].X[a]) / dt, 2);
  return std::sqrt(s);
}

// The first cycle ≥ from with a torque-off command, or rows.size().
inline std::size_t first_torque_off(const std::vector<Row>& rows, std::size_t from) {
  for (std::size_t k = from; k < rows.size(); ++k)
    if (rows[k].mode == kTorqueOff) return k;
  return rows.size();
}

inline pkm::JointVector limits_of(const Cell& c) {
  return c.robot.effort_limits();
}

/// The cycles of the cell's run: its scenario's duration × rate + 1.
inline long long sample_count_of(const Cell& c) {
  return pkm::scenarios::Scenario::load(c.scenario).samples();
}

// pkmctl as an operator would use it; its exit status in `status`.
inline std::string pkmctl(const std::string& args, int* status = nullptr) {
  std::string out;
  FILE* pipe = popen((std::string(PKMCTL) + " " + args + " 2>&1").c_str(), "r");
  char buf[512];
  while (pipe && fgets(buf, sizeof buf, pipe)) out += buf;
  const int s = pipe ? pclose(pipe) : -1;
  if (status) *status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  return out;
}

// pkmctl on `cell` (--graph), run on the cell's pkmctl host for a multi-host cell.
inline std::string pkmctl_on(const Cell& cell, const std::string& args, int* status = nullptr) {
  if (cell.pkmctl_host.empty()) return pkmctl(args + " --graph " + cell.graph, status);
  std::string out;
  const std::string command = cell.pkmctl_prefix + PKMCTL + " " + args + " --graph " + cell.graph +
                              " --host " + cell.pkmctl_host + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  char buf[512];
  while (pipe && fgets(buf, sizeof buf, pipe)) out += buf;
  const int s = pipe ? pclose(pipe) : -1;
  if (status) *status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  return out;
}

// A request as any DDS participant of the cell could write it (pkmctl checks its own
// arguments; the supervisor must not rely on that): the supervisor's reply, if any within 3 s.
inline std::optional<msg::Reply> raw_request(const Cell& cell, msg::RequestVerb verb,
                                             const std::string& argument) {
  using namespace std::chrono_literals;
  const auto graph = pkm::scenarios::Graph::load(cell.graph);
  pkm::runtime::NodeLoop loop;
  pkm::runtime::Participant participant(
      {"raw_client", "", "pkm_loopback", graph.domain(), graph.prefix(), 1.0,
       pkm::runtime::parse_backend(graph.backend()), "", false, ""});
  pkm::runtime::Writer<msg::Request> requests(participant, "request",
                                              pkm::runtime::TopicKind::kRequest);
  pkm::runtime::Reader<msg::Reply> replies(participant, "reply", pkm::runtime::TopicKind::kReply);
  loop.watch(requests);
  loop.watch(replies);
  // Discovery first (a new participant takes a moment), then 3 s for the answer.
  const auto matched_by = std::chrono::steady_clock::now() + 5s;
  while ((requests.core().matched() == 0 || replies.core().matched() == 0) &&
         std::chrono::steady_clock::now() < matched_by) {
    loop.wait(20ms);
    (void)loop.drain_events();  // the match counts follow the drained events
  }
  const auto until = std::chrono::steady_clock::now() + 3s;
  msg::Request r;

  r.request_id(static_cast<std::uint64_t>(getpid()) << 32 | static_cast<unsigned>(verb) << 8 |
               (argument.empty() ? 0u : static_cast<unsigned char>(argument[0])));
  r.client("raw_client");
  r.target("supervisor");
  r.verb(verb);
  r.argument(argument);
  auto resend = std::chrono::steady_clock::now();
  msg::Reply y;
  while (std::chrono::steady_clock::now() < until) {
    if (std::chrono::steady_clock::now() >= resend) {
      requests.write(r);  // volatile: until answered (a repeat is answered, not acted on twice)
      resend += 250ms;
    }
    loop.wait(20ms);
    (void)loop.drain_events();
    while (replies.take(y))
      if (y.request_id() == r.request_id()) return y;
  }
  return std::nullopt;
}

// Polls `pkmctl status` until the supervisor reports `state` (or `timeout_s` passes).
inline bool wait_for_supervisor(const Cell& cell, const std::string& state, double timeout_s) {
  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::milliseconds(static_cast<int>(timeout_s * 1e3));
  while (std::chrono::steady_clock::now() < until) {
    // The supervisor's report only: status waits for every node it is asked about (up to
    // --wait), and a node cut off (a partition, a kill) never reports.
    const std::string out = pkmctl_on(cell, "status --json --node supervisor");
    if (out.find("\"node\": \"supervisor\", \"state\": \"" + state + "\"") != std::string::npos)
      return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

// Node `name` of `graph` (the executable `program`) as a process, its log in dir/name.log: for
// the tests whose cell is not a Cell (several controllers).
inline Process node_process(const std::string& graph, const std::string& dir,
                            const std::string& name, const std::string& program,
                            const std::string& extra = {}) {
  return Process(cell::testing::program(program) + " --graph " + graph + " --node " + name + extra,
                 dir + "/" + name + ".log");
}

/// The drive loop's process of a graph with `process { name: "drive_loop" … }`: the plant records
/// to DIR/plant.csv; its log is DIR/drive_loop.log.
inline Process drive_loop_process(const std::string& graph, const std::string& dir) {
  return Process(program("pkm_process") + " --graph " + graph +
                     " --process drive_loop --record plant_server=" + dir + "/plant.csv",
                 dir + "/drive_loop.log");
}

// Polls `pkmctl status` of `graph` until its supervisor runs (at most `timeout_s`, at least one
// question); `said`: what the last one answered, timed (for a failure's message).
inline bool supervisor_running(const std::string& graph, double timeout_s,
                               std::string* said = nullptr) {
  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::milliseconds(static_cast<int>(timeout_s * 1e3));
  do {
    const auto asked = std::chrono::steady_clock::now();
    // Up to 10 s for the supervisor's report: a secure cell's handshakes with a new pkmctl took
    // longer than 5 s under the suite's load (the supervisor ran; status had not heard it yet).
    const std::string out = pkmctl("status --json --wait 10 --node supervisor --graph " + graph);
    if (said)
      *said = out + " (after " +
              std::to_string(
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - asked).count()) +
              " s)";
    if (out.find("\"node\": \"supervisor\", \"state\": \"running\"") != std::string::npos)
      return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  } while (std::chrono::steady_clock::now() < until);
  return false;
}

// Starts `cell` and waits until its supervisor runs; false (a test failure, the cell finished and
// its events and logs printed) when it never does. No retry: a realtime start that never ran was
// the setpoint backlog fighting the loop for its CPU (fixed: the plant's start gate), not a host
// stall to try again.
// Every thread of the cell's processes: scheduling class, RT priority, CPU, state, where it
// waits, CPU share (a start that never runs: which thread held the loop's CPU?).
inline std::string thread_report(const Cell& cell) {
  std::string pids;
  for (const auto& p : cell.nodes)
    if (p.pid > 0) pids += (pids.empty() ? "" : ",") + std::to_string(p.pid);
  if (cell.controller && cell.controller->pid > 0)
    pids += (pids.empty() ? "" : ",") + std::to_string(cell.controller->pid);
  if (pids.empty()) return {};
  // The node processes are the children of the `sh -c exec …` the harness forks (often the same
  // process): their threads, and those of their children.
  return run("ps -L -o pid,tid,cls,rtprio,psr,stat,wchan:24,pcpu,comm --ppid " + pids + " -p " +
             pids + " 2>&1");
}

inline bool start_running(Cell& cell) {
  cell.start();
  if (wait_for_supervisor(cell, "running", 20)) return true;
  const std::string threads = thread_report(cell);
  cell.finish(30);
  ADD_FAILURE() << "the supervisor was not seen running:\n"
                << describe(cell.events()) << cell.logs() << "threads when it was given up:\n"
                << threads;
  return false;
}

// The operator's stop mid-motion: the cell started and running, `after_ms` later `pkmctl stop
// --category C`. False (a test failure, with pkmctl's output) when the cell never ran or the stop
// was refused.
inline bool operator_stop(Cell& cell, int category, int after_ms = 500) {
  if (!start_running(cell)) return false;
  std::this_thread::sleep_for(std::chrono::milliseconds(after_ms));
  int status = -1;
  const std::string out =
      pkmctl("stop --category " + std::to_string(category) + " --graph " + cell.graph, &status);
  if (status == 0) return true;
  ADD_FAILURE() << "stop refused: " << out;
  return false;
}

// ... then, once the supervisor is `state` (stopped, holding) and `after_ms` later, `pkmctl
// reset`: its output (`status`: its exit status), or "" (a test failure) when never `state`.
inline std::string operator_reset(Cell& cell, const std::string& state, int& status,
                                  int after_ms = 500) {
  if (!wait_for_supervisor(cell, state, 10)) {
    ADD_FAILURE() << "the supervisor was not seen " << state << ":\n" << cell.logs();
    return "";
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(after_ms));
  return pkmctl("reset --graph " + cell.graph, &status);
}

// The detail of `node`'s last status in a recording ("" if it has none), e.g. the supervisor's
// "active=b (end of run)".
inline std::string last_status_detail(const std::string& mcap, const std::string& node) {
  std::string detail;
  for (const auto& x : recorded<msg::NodeStatus>(mcap, "status"))
    if (node == x.node().c_str()) detail = x.detail().c_str();
  return detail;
}

// The highest cycle node `node` reported in its recorded statuses (0: none).
inline unsigned long long last_recorded_cycle(const std::string& mcap, const std::string& node) {
  unsigned long long cycle = 0;
  for (const auto& x : recorded<msg::NodeStatus>(mcap, "status"))
    if (node == x.node().c_str()) cycle = std::max<unsigned long long>(cycle, x.cycle());
  return cycle;
}

inline std::optional<msg::Event> find_event_text(const std::vector<msg::Event>& events,
                                                 const std::string& text) {
  for (const auto& e : events)
    if (std::string(e.text().c_str()).find(text) != std::string::npos) return e;
  return std::nullopt;
}

// The efforts of an in-process run per cycle, from its CSV (`Scenario::run(dir)` writes one per
// controller: t, (Xd, X)×m, (qd, q, effort)×n per row).
inline std::vector<std::vector<double>> in_process_efforts(const std::string& csv_path, int n) {
  std::vector<std::vector<double>> out;
  std::ifstream csv(csv_path);
  std::string line;
  std::getline(csv, line);  // header
  while (std::getline(csv, line)) {
    std::vector<double> v;
    std::stringstream cells(line);
    for (std::string c; std::getline(cells, c, ',');) v.push_back(std::stod(c));
    std::vector<double> effort;
    for (int i = 0; i < n; ++i) effort.push_back(v[v.size() - 3 * n + 3 * i + 2]);
    out.push_back(effort);
  }
  return out;
}

// The largest step between consecutive efforts of a run.
inline double largest_step(const std::vector<std::vector<double>>& efforts) {
  double worst = 0;
  for (std::size_t k = 1; k < efforts.size(); ++k)
    for (std::size_t i = 0; i < efforts[k].size(); ++i)
      worst = std::max(worst, std::abs(efforts[k][i] - efforts[k - 1][i]));
  return worst;
}

// What a take-over adds to the fault-free run's own step between consecutive commands, cycle by
// cycle over [from, to): the take-over may land where the trajectory's own step is largest.
inline double added_step(const std::vector<Row>& rows,
                         const std::vector<std::vector<double>>& fault_free, long long from,
                         long long to) {
  double added = 0;
  to = std::min(
      {to, static_cast<long long>(rows.size()), static_cast<long long>(fault_free.size())});
  for (long long k = std::max(1LL, from); k < to; ++k)
    for (std::size_t i = 0; i < fault_free[k].size(); ++i)
      added = std::max(added, std::abs((rows[k].commanded[i] - rows[k - 1].commanded[i]) -
                                       (fault_free[k][i] - fault_free[k - 1][i])));
  return added;
}

}  // namespace pkm::cell::testing
