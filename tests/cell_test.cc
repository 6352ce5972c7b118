// The distributed cell against the in-process simulator: the same scenario run through the four
// loop processes (trajectory, controller, supervisor, plant_server) in lockstep gives the same
// per-sample efforts (within 1e-12) and the same RMSE as sim::ClosedLoop. Start order random.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "pkm/robots/catalogue.h"

#include <pkm/msg/pkm_msgs.h>

#include "cell_harness.h"
#include "launch_json.h"
#include "loopback_watch.h"
#include "netns_hosts.h"
#include "pkm/recording/mcap.h"
#include "pkm/recording/mcap_series.h"
#include "pkm/runtime/message_traits.h"
#include "pkm/runtime/qos.h"
#include "pkm/scenarios/graph.h"
#include "pkm/scenarios/scenario.h"

namespace {

using namespace pkm::cell::testing;

std::vector<std::vector<double>> read_efforts(const std::string& path, bool in_process, int n) {
  std::vector<std::vector<double>> rows;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
    std::vector<double> effort;
    if (in_process) {  // t, (Xd, X)×m, (qd, q, effort)×n: efforts are every third from the end
      for (int i = 0; i < n; ++i) effort.push_back(v[v.size() - 3 * n + 3 * i + 2]);
    } else {  // k, fresh, latency_ns, mode, commanded×n, applied×n, X×m
      effort.assign(v.begin() + 4 + n, v.begin() + 4 + 2 * n);
    }
    rows.push_back(effort);
  }
  return rows;
}

// The recording's structure: magic, schemas (omgidl) and channels (cdr) for the four loop topics,
// and every message decodes with its generated type.
// The plant's typed result(s) in a recording.
std::vector<pkm::msg::RunResult> recorded_results(const std::string& path) {
  using namespace pkm;
  std::vector<msg::RunResult> out;
  const auto c = recording::read_mcap(path);
  for (const auto& m : c.messages)
    if (msg::RunResult x; c.channels.at(m.channel_id).topic.ends_with("/result") &&
                          runtime::deserialize(m.data.data(), m.data.size(), x))
      out.push_back(x);
  return out;
}

void check_recording(const std::string& path, bool complete, int min_states) {
  using namespace pkm;
  const auto c = recording::read_mcap(path);
  ASSERT_TRUE(c.leading_magic) << path;
  EXPECT_EQ(c.error, "");
  EXPECT_EQ(c.complete, complete);
  // the loop topics, status, events, rejections, the run's result, resume, active, request,
  // reply, goal, goal_status
  ASSERT_EQ(c.channels.size(), 14u);
  for (const auto& s : c.schemas) EXPECT_EQ(s.encoding, "omgidl");
  int states = 0, failures = 0, statuses = 0;
  for (const auto& m : c.messages) {
    const auto& topic = c.channels.at(m.channel_id).topic;
    bool ok = false;
    if (topic.ends_with("state")) {
      msg::JointState x;
      ok = runtime::deserialize(m.data.data(), m.data.size(), x) && x.actuator_count() > 0;
      ++states;
    } else if (topic.ends_with("setpoint")) {
      msg::SetpointBatch x;
      ok = runtime::deserialize(m.data.data(), m.data.size(), x) && x.count() > 0 &&
           x.count() <= msg::MAX_SETPOINT_BATCH && x.samples()[0].pose_count() == 4;
    } else if (topic.ends_with("effort")) {
      msg::Effort x;
      ok = runtime::deserialize(m.data.data(), m.data.size(), x) && x.actuator_count() > 0;
    } else if (topic.ends_with("command")) {
      msg::Command x;
      ok = runtime::deserialize(m.data.data(), m.data.size(), x) && x.actuator_count() > 0;
    } else if (topic.ends_with("goal_status")) {
      msg::GoalStatus x;
      ok = runtime::deserialize(m.data.data(), m.data.size(), x);
    } else if (topic.ends_with("goal")) {
      msg::MotionGoal x;
      ok = runtime::deserialize(m.data.data(), m.data.size(), x);
    } else if (topic.ends_with("status")) {
      msg::NodeStatus x;
      ok = runtime::deserialize(m.data.data(), m.data.size(), x) && x.node().size() > 0 &&
           x.schema_version() == msg::MSG_SCHEMA_VERSION;
      ++statuses;
    } else if (topic.ends_with("events")) {
      msg::Event x;
      ok = runtime::deserialize(m.data.data(), m.data.size(), x) && x.node().size() > 0;
    } else if (topic.ends_with("rejections")) {
      msg::Rejection x;
      ok = runtime::deserialize(m.data.data(), m.data.size(), x) && x.controller_id().size() > 0 &&
           x.check().size() > 0;
    } else if (topic.ends_with("result")) {
      msg::RunResult x;
      ok = runtime::deserialize(m.data.data(), m.data.size(), x) && x.samples() > 0;
    } else if (topic.ends_with("active")) {
      msg::ActiveController x;
      ok = runtime::deserialize(m.data.data(), m.data.size(), x) && x.controller_id().size() > 0;
    } else if (topic.ends_with("request")) {
      msg::Request x;
      ok = runtime::deserialize(m.data.data(), m.data.size(), x);
    } else if (topic.ends_with("reply")) {
      msg::Reply x;
      ok = runtime::deserialize(m.data.data(), m.data.size(), x);
    }
    failures += !ok;
  }
  std::printf("[figure] %s: %zu messages (%d states), %d undecodable, complete %d\n", path.c_str(),
              c.messages.size(), states, failures, c.complete);
  EXPECT_EQ(failures, 0);
  EXPECT_GT(statuses, 0);  // the nodes' status is on record too
  // The state is best-effort by design (a late sample is worthless to the loop): a recorder on a
  // loaded 2-core host may drop a few; the logger counts the gaps. Require nearly all.
  EXPECT_GE(states, 0.95 * min_states);
}

// How a distributed run is made, beyond its scenario.
struct CellRun {
  // Every other interface is watched while the graph runs (its first 8 s: discovery and most of
  // the run): the whole graph stays on loopback.
  bool watch_loopback = false;
  // The commands the scenario's loss model drops or delays (the plant counts them as missed).
  int lost = 0;
  // More graph text; it may replace the loss model (plant.command_loss): the in-process
  // reference runs the graph's scenario.
  std::string graph_extra = {};
  // A multi-host graph: the prefix that runs a node program on its host.
  std::function<std::string(const std::string&)> on_host = {};
  // DDS Security: the graph's PKI, made for it by `pkmctl security init` in DIR/pki, with these
  // options.
  bool secure = false;
  std::string security_init = {};
  // Processes that run beside the cell (given the graph file and the run's directory: shell
  // commands); DIR/cell_done exists once the cell's nodes have ended. Their outputs, in order,
  // go to `alongside_output`.
  std::function<std::vector<std::string>(const std::string&, const std::string&)> alongside = {};
  std::vector<std::string>* alongside_output = nullptr;
  // Nodes composed into one process (graph `process { name: "composed" }`, pkm_process); the
  // default graph's nodes are named after their kinds.
  std::vector<std::string> composed = {};
};

// The graph text of a `process` section named "composed" hosting `nodes`.
std::string composed_section(const std::vector<std::string>& nodes) {
  std::string list;
  for (const auto& n : nodes) list += (list.empty() ? "\"" : ", \"") + n + "\"";
  return "process { name: \"composed\" node: [" + list + "] }\n";
}

// The processes of a cell run: one command line (program, then its options) per process.
std::vector<std::string> cell_commands(const std::string& dir,
                                       const std::vector<std::string>& composed) {
  const std::vector<std::pair<std::string, std::string>> nodes = {
      {"trajectory", ""},
      {"controller", ""},
      {"supervisor", ""},
      {"plant_server", dir + "/record.csv"},
      {"logger", dir + "/run.mcap"}};
  std::vector<std::string> commands;
  std::string host = "pkm_process --process composed";
  for (const auto& [name, record] : nodes) {
    const bool in = std::count(composed.begin(), composed.end(), name) > 0;
    if (in && !record.empty()) host += " --record " + name + "=" + record;
    if (!in) commands.push_back(name + (record.empty() ? "" : " --record " + record));
  }
  if (!composed.empty()) commands.push_back(host);
  return commands;
}

// How many messages the recording holds per topic (the name after the prefix).
// Per topic, what the recording holds: the loop's topics by distinct cycle (a state the lockstep
// plant re-sent after 20 ms without a command, and the effort and command that answered it
// again, are the same cycle: on a loaded machine the separate layout re-sends more), the others
// by message.
std::map<std::string, int> recorded_counts(const std::string& path) {
  std::map<std::string, int> counts;
  std::map<std::string, std::set<std::uint64_t>> cycles;
  const auto c = pkm::recording::read_mcap(path);
  for (const auto& m : c.messages) {
    const auto& full = c.channels.at(m.channel_id).topic;
    const std::string topic = full.substr(full.rfind('/') + 1);
    auto seq_of = [&](auto sample) -> std::optional<std::uint64_t> {
      if (!pkm::runtime::deserialize(m.data.data(), m.data.size(), sample)) return std::nullopt;
      return sample.seq();
    };
    std::optional<std::uint64_t> seq;
    if (topic == "state") seq = seq_of(pkm::msg::JointState{});
    if (topic == "effort") seq = seq_of(pkm::msg::Effort{});
    if (topic == "command") seq = seq_of(pkm::msg::Command{});
    if (seq)
      cycles[topic].insert(*seq);
    else
      ++counts[topic];
  }
  for (const auto& [topic, seqs] : cycles) counts[topic] = static_cast<int>(seqs.size());
  return counts;
}

// Issue 28: the logger records every sample of the reliable topics that was published, the last
// ones too (its final drain once skipped the setpoints): the setpoint batches the trajectory cut
// (blocks of 16 indices, MAX_SETPOINT_BATCH), the run's one result, and the events — one log line
// each where its node published it (Node::publish_event), in the cell's node logs in `dir` (not
// those of what runs beside it: an intruder's events never reach a secure cell).
void expect_every_reliable_sample_recorded(const std::string& dir, int samples) {
  auto recorded = recorded_counts(dir + "/run.mcap");
  int logged_events = 0;
  const std::set<std::string> cell = {"trajectory", "controller",   "supervisor",
                                      "logger",     "plant_server", "pkm_process"};
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".log" || !cell.count(entry.path().stem().string())) continue;
    std::ifstream in(entry.path());
    for (std::string line; std::getline(in, line);)
      logged_events += line.find("] cycle ") != std::string::npos &&
                       (line.find(": event: ") != std::string::npos ||
                        line.find(": event (stop category") != std::string::npos);
  }
  const int batches = (samples + pkm::msg::MAX_SETPOINT_BATCH - 1) / pkm::msg::MAX_SETPOINT_BATCH;
  EXPECT_EQ(recorded["setpoint"], batches) << samples << " setpoints";
  EXPECT_EQ(recorded["result"], 1);
  EXPECT_EQ(recorded["events"], logged_events);
  std::printf("[figure] recorded %d setpoint batches of %d, %d events of %d published\n",
              recorded["setpoint"], batches, recorded["events"], logged_events);
}

void expect_same_as_in_process(const std::string& scenario_file, int n, int domain,
                               const CellRun& how = {}) {
  const bool watch_loopback = how.watch_loopback, secure = how.secure;
  const int lost = how.lost;
  const auto& on_host = how.on_host;
  const std::string scenario =
      scenario_file.front() == '/' ? scenario_file : kData + "/" + scenario_file;
  const std::string dir =
      ::testing::TempDir() + "/cell_" + std::to_string(getpid()) + "_" + std::to_string(domain);
  std::filesystem::create_directories(dir);
  // Secure: the graph's PKI, made for it by `pkmctl security init` (DDS Security, issue 14).
  const std::string graph =
      write_graph(dir, scenario, domain, "t/",
                  how.graph_extra + (how.composed.empty() ? "" : composed_section(how.composed)),
                  secure ? "security: \"pki\"" : "");
  if (secure) {
    std::filesystem::remove_all(dir + "/pki");
    const std::string init = run(std::string(PKMCTL) + " security init " + graph + " --out " + dir +
                                 "/pki " + how.security_init + " 2>&1; echo exit $?");
    ASSERT_NE(init.find("exit 0"), std::string::npos) << init;
  }
  // In-process reference: controller 0 of the graph's scenario.
  const auto s = pkm::scenarios::Graph::load(graph).scenario();
  const auto reference = s.run(dir + "/in_process");
  const std::string ip_csv =
      dir + "/in_process/" + s.spec().name() + "_" + reference.controllers[0].label + ".csv";
  // The cell, started in a random order.
  const std::string common = " --graph " + graph;
  std::unique_ptr<pkm::testing::LoopbackWatch> watch;
  if (watch_loopback) {
    watch = std::make_unique<pkm::testing::LoopbackWatch>(8);
    ASSERT_TRUE(watch->ok()) << watch->why();
  }
  std::vector<std::string> nodes = cell_commands(dir, how.composed);
  // What runs beside the cell starts first: it is there for the whole run.
  const std::vector<std::string> beside =
      how.alongside ? how.alongside(graph, dir) : std::vector<std::string>{};
  std::vector<std::string> beside_output(beside.size());
  std::filesystem::remove(dir + "/cell_done");
  std::vector<std::thread> beside_threads;
  for (std::size_t i = 0; i < beside.size(); ++i)
    beside_threads.emplace_back([&, i] { beside_output[i] = run(beside[i]); });
  std::mt19937 rng(std::random_device{}());
  std::shuffle(nodes.begin(), nodes.end(), rng);
  std::string order;
  std::vector<std::thread> threads;
  std::string plant_output;
  for (const auto& node : nodes) {
    order += node.substr(0, node.find(' ')) + " ";
    // A hung run ends (the bound is 3× what a lockstep Dual-V run takes alone on this host: under
    // the suite's other jobs it measured 65 s against 20 s).
    const std::string program = node.substr(0, node.find(' '));
    const std::string command = "timeout 150 " + (on_host ? on_host(program) : std::string()) +
                                program_command(node) + common + " 2>" + dir + "/" + program +
                                ".log";
    const bool is_plant = node.rfind("plant_server", 0) == 0 ||
                          (node.rfind("pkm_process", 0) == 0 &&
                           std::count(how.composed.begin(), how.composed.end(), "plant_server"));
    threads.emplace_back([&, command, is_plant] {
      const std::string out = run(command);
      if (is_plant) plant_output = out;
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  for (auto& t : threads) t.join();
  std::ofstream(dir + "/cell_done") << "";
  for (auto& t : beside_threads) t.join();
  if (how.alongside_output) *how.alongside_output = beside_output;
  SCOPED_TRACE("start order: " + order + "(logs in " + dir + ")");
  if (watch) {
    EXPECT_EQ(watch->finish(), "") << "the graph left loopback";
  }
  ASSERT_NE(plant_output.find("\"fault\": false"), std::string::npos) << plant_output;
  const auto ours = read_efforts(dir + "/record.csv", false, n);
  const auto theirs = read_efforts(ip_csv, true, n);
  ASSERT_EQ(ours.size(), theirs.size());
  ASSERT_EQ(static_cast<int>(ours.size()), reference.controllers[0].run.samples);
  double worst = 0;
  for (std::size_t k = 0; k < ours.size(); ++k)
    for (int i = 0; i < n; ++i) worst = std::max(worst, std::abs(ours[k][i] - theirs[k][i]));
  std::printf("[figure] %s: %zu samples, worst effort difference %.3e\n", scenario_file.c_str(),
              ours.size(), worst);
  EXPECT_LE(worst, 1e-12);
  char rmse[64];
  std::snprintf(rmse, sizeof rmse, "\"rmse_translation_mm\": %.17g",
                reference.controllers[0].run.rmse_translation_mm);
  EXPECT_NE(plant_output.find(rmse), std::string::npos) << plant_output << " vs " << rmse;
  // The typed result says the same, to the bit (what pkmctl reports).
  const auto results = recorded_results(dir + "/run.mcap");
  ASSERT_EQ(results.size(), 1u);
  EXPECT_EQ(results[0].rmse_translation_mm(), reference.controllers[0].run.rmse_translation_mm);
  EXPECT_EQ(results[0].samples(), reference.controllers[0].run.samples);
  EXPECT_FALSE(results[0].fault());
  EXPECT_EQ(results[0].missed_commands(), lost);
  check_recording(dir + "/run.mcap", /*complete=*/true, static_cast<int>(ours.size()));
  expect_every_reliable_sample_recorded(dir, static_cast<int>(ours.size()));
}

std::string cell_dir(int domain) {
  return ::testing::TempDir() + "/cell_" + std::to_string(getpid()) + "_" + std::to_string(domain);
}

// Issue 27: the loop (plant, supervisor, controller) composed into one process, each node a
// component in its own thread: lockstep still equals the in-process run to the bit, and a logger
// in another process records the same streams as from the separate layout — every sample between
// the components also went out on DDS.
TEST(ComposedCell, TheComposedLoopEqualsInProcessAndRecordsWhatTheSeparateLayoutDoes) {
  const int separate = 120 + getpid() % 20, composed = separate + 20;
  expect_same_as_in_process("small_delta.pbtxt", 3, separate);
  expect_same_as_in_process("small_delta.pbtxt", 3, composed,
                            {.composed = {"plant_server", "supervisor", "controller"}});
  const auto a = recorded_counts(cell_dir(separate) + "/run.mcap");
  const auto b = recorded_counts(cell_dir(composed) + "/run.mcap");
  std::string figures;
  for (const auto& [topic, n] : a)
    figures += topic + " " + std::to_string(n) + "/" +
               std::to_string(b.count(topic) ? b.at(topic) : 0) + " ";
  std::printf("[figure] recorded per topic, separate/composed: %s\n", figures.c_str());
  auto count = [](const std::map<std::string, int>& m, const char* topic) {
    return m.count(topic) ? m.at(topic) : 0;
  };
  // Streams a reader never loses (reliable, deep or transient-local): exactly the same.
  for (const char* topic : {"setpoint", "result", "active"})
    EXPECT_EQ(count(a, topic), count(b, topic)) << topic;
  // The loop's own samples reach a logger in another process through keep-last-1 writers (the
  // loop needs the newest; LIMITS.md): a logger starved on a loaded machine can miss a few in
  // either layout (seen once: 8 efforts of 2 401 under the full suite). Both layouts record the
  // stream, each within 1 % of the run's cycles.
  constexpr int kCycles = 2401;
  for (const char* topic : {"state", "effort", "command"})
    for (const auto* m : {&a, &b}) EXPECT_GE(count(*m, topic), kCycles * 99 / 100) << topic;
}

// The longest stretch of cycles between two progress reports (statuses) of the running plant.
long long longest_progress_gap(const std::string& recording) {
  const auto c = pkm::recording::read_mcap(recording);
  std::vector<long long> reported;
  for (const auto& m : c.messages) {
    pkm::msg::NodeStatus status;
    if (c.channels.at(m.channel_id).topic.ends_with("/status") &&
        pkm::runtime::deserialize(m.data.data(), m.data.size(), status) &&
        status.node() == std::string("plant_server") && status.state() == pkm::msg::NODE_RUNNING)
      reported.push_back(static_cast<long long>(status.last_seq()));
  }
  std::sort(reported.begin(), reported.end());
  long long gap = 0;
  for (std::size_t i = 1; i < reported.size(); ++i)
    gap = std::max(gap, reported[i] - reported[i - 1]);
  return reported.size() < 2 ? -1 : gap;
}

// All five nodes in one process: nothing crosses a process, and the run is still the
// in-process one, recorded whole. The plant reports its progress every quarter of the setpoint
// window however fast lockstep runs (its progress paces the trajectory: reported only every
// 20 ms, the run waited for setpoints a window at a time, 1 000 cycles between reports).
TEST(ComposedCell, AllFiveNodesInOneProcessEqualInProcess) {
  const int domain = 80 + getpid() % 20;
  expect_same_as_in_process(
      "small_delta.pbtxt", 3, domain,
      {.composed = {"trajectory", "controller", "supervisor", "plant_server", "logger"}});
  const long long gap = longest_progress_gap(cell_dir(domain) + "/run.mcap");
  std::printf("[figure] longest stretch between the plant's progress reports: %lld cycles\n", gap);
  EXPECT_GE(gap, 0) << "fewer than two progress reports recorded";
  EXPECT_LE(gap, pkm::runtime::kSetpointWindow / 4);
}

// The run waits for the logger to record: started 1.5 s after every other node, the logger still
// records every state from cycle 0 (the plant's start gate waits until the logger's readers have
// matched the loop's writers; before, the run went ahead and the recording lacked its start).
TEST(DistributedCell, TheRunWaitsForTheLoggerAndTheRecordingStartsAtCycleZero) {
  const std::string dir = test_dir("late_logger");
  const std::string graph =
      write_graph(dir, kData + "/small_delta.pbtxt", private_domain(9), "late_logger/");
  std::vector<std::thread> threads;
  auto start = [&](const std::string& program, const std::string& extra) {
    threads.emplace_back([=] {
      (void)run("timeout 120 " + pkm::cell::testing::program(program) + " --graph " + graph +
                extra + " 2>" + dir + "/" + program + ".log");
    });
  };
  for (const char* program : {"trajectory", "controller", "supervisor"}) start(program, "");
  start("plant_server", " --record " + dir + "/record.csv");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  start("logger", " --record " + dir + "/run.mcap");
  for (auto& t : threads) t.join();
  long long first = -1, states = 0;
  const auto c = pkm::recording::read_mcap(dir + "/run.mcap");
  for (const auto& m : c.messages) {
    if (!c.channels.at(m.channel_id).topic.ends_with("/state")) continue;
    pkm::msg::JointState s;
    if (!pkm::runtime::deserialize(m.data.data(), m.data.size(), s)) continue;
    if (first < 0 || static_cast<long long>(s.seq()) < first)
      first = static_cast<long long>(s.seq());
    ++states;
  }
  std::printf("[figure] logger started 1.5 s late: first recorded state %lld, %lld states\n", first,
              states);
  EXPECT_EQ(first, 0);
  EXPECT_GE(states, 2401);
}

// A recording split by time (the graph's logger.max_file_seconds): a series of files, each complete
// and readable alone with every topic's channel and the controller in force, holding between them
// every state of the run once and in order — what an all-day cell records instead of one
// unbounded file.
TEST(DistributedCell, ASplitRecordingIsCompleteFilesHoldingEveryStateOnce) {
  const std::string dir = test_dir("split_recording");
  const std::string graph =
      write_graph(dir, kData + "/small_delta.pbtxt", private_domain(10), "split/",
                  // 2 401 cycles at most 500 a second: ≥ 4.8 s, 5 files
                  "logger { max_file_seconds: 1 }\n"
                  "plant { lockstep_max_rate_hz: 500 }");
  std::vector<std::thread> threads;
  for (const char* program : {"trajectory", "controller", "supervisor", "plant_server", "logger"})
    threads.emplace_back([=] {
      const std::string record =
          std::string(program) == "logger" ? " --record " + dir + "/run.mcap" : std::string();
      (void)run("timeout 120 " + pkm::cell::testing::program(program) + " --graph " + graph +
                record + " >" + dir + "/" + program + ".out 2>" + dir + "/" + program + ".log");
    });
  for (auto& t : threads) t.join();
  const auto files = pkm::recording::series_files(dir + "/run.mcap");
  EXPECT_FALSE(std::filesystem::exists(dir + "/run.mcap"));
  EXPECT_GE(files.size(), 3u) << read_text(dir + "/logger.log");
  std::vector<long long> seqs;
  std::size_t channels = 0;
  for (const auto& f : files) {
    const auto c = pkm::recording::read_mcap(f);
    EXPECT_TRUE(c.complete) << f;
    EXPECT_EQ(c.error, "") << f;
    if (channels == 0) channels = c.channels.size();
    EXPECT_EQ(c.channels.size(), channels) << f << ": every file has every topic's channel";
    // Which controller drives (said once, latched): in every file, read alone.
    EXPECT_TRUE(std::any_of(
        c.messages.begin(), c.messages.end(),
        [&](const auto& m) { return c.channels.at(m.channel_id).topic.ends_with("/active"); }))
        << f << " does not say which controller drives";
    for (const auto& m : c.messages) {
      if (!c.channels.at(m.channel_id).topic.ends_with("/state")) continue;
      pkm::msg::JointState s;
      if (pkm::runtime::deserialize(m.data.data(), m.data.size(), s))
        seqs.push_back(static_cast<long long>(s.seq()));
    }
  }
  // The logger prints every file it wrote.
  const std::string said = read_text(dir + "/logger.out");
  for (const auto& f : files) EXPECT_NE(said.find(f.string()), std::string::npos) << said;
  // The plant's run-over state (seq 2 401, sent up to five times) ends the series.
  const auto over = std::find(seqs.begin(), seqs.end(), 2401);
  EXPECT_NE(over, seqs.end()) << "the run-over state is missing";
  for (auto it = over; it != seqs.end(); ++it) EXPECT_EQ(*it, 2401);
  seqs.erase(over, seqs.end());
  std::printf("[figure] split recording: %zu files, %zu states\n", files.size(), seqs.size());
  ASSERT_EQ(seqs.size(), 2401u);
  for (long long k = 0; k < 2401; ++k) ASSERT_EQ(seqs[k], k);
}

TEST(DistributedCell, DeltaLockstepEqualsInProcessAndStaysOnLoopback) {
  expect_same_as_in_process("small_delta.pbtxt", 3, 160 + getpid() % 20, {.watch_loopback = true});
}

// The command-loss model is the link's, so a lossy lockstep cell (the plant drops the commands
// the model says, and its drives hold) still equals the in-process run, per sample.
TEST(DistributedCell, DeltaLockstepWithLostCommandsEqualsInProcess) {
  // 5 % of 2 400 cycles and four 8-cycle bursts: 158 with this seed (CommandLoss's own test
  // checks the statistics).
  expect_same_as_in_process("small_delta_lossy.pbtxt", 3, 100 + getpid() % 20, {.lost = 158});
}

// Issue 11 through the real processes: the main job's experiment (exp6, adaptive RISE, 20 s at
// 1 kHz, 8 s as the main job) with 2 % random drops and a 40-cycle burst every 2 s runs to its end
// without a stop, equal to the in-process run per sample, within 1.5× of the lossless RMSE_T.
TEST(DistributedCell, TheMainJobsExperimentRidesOutLostCommandsInLockstep) {
  const std::string dir = ::testing::TempDir() + "/cell_loss_" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  std::ifstream in(kData + "/../../files/exp6_delta_rise_vs_adaptive_rise_payload.pbtxt");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto first = text.find("controller {"), second = text.find("controller {", first + 1);
  ASSERT_NE(second, std::string::npos);
  text.erase(first, second - first);  // adaptive RISE only: the main job's active controller
  text.replace(text.find("duration_s: 20"), 14, "duration_s: 8");  // the main job's length
  const std::string lossless_path = dir + "/exp6_arise.pbtxt";
  std::ofstream(lossless_path) << text;
  const std::string drives = "drives { one_sample_delay: true }";
  ASSERT_NE(text.find(drives), std::string::npos);
  text.replace(text.find(drives), drives.size(),
               "drives { one_sample_delay: true command_loss { drop_probability: 0.02 "
               "burst_cycles: 40 burst_every_s: 2 seed: 3 } }");
  const std::string lossy_path = dir + "/exp6_arise_lossy.pbtxt";
  std::ofstream(lossy_path) << text;
  const auto lossless = pkm::scenarios::Scenario::load(lossless_path).run();
  const auto lossy_scenario = pkm::scenarios::Scenario::load(lossy_path);
  const auto lossy = lossy_scenario.run();
  // The commands the link loses (the plant counts them as missed).
  const auto realism = lossy_scenario.sensors_and_drives();
  pkm::sim::CommandLoss loss(realism.command_loss, 1.0 / lossy_scenario.rate_hz());
  int lost = 0;
  for (int k = 1; k < lossy.controllers[0].run.samples; ++k)
    lost += loss.fate(k) == pkm::sim::CommandFate::kLost;
  std::printf(
      "[figure] exp6 adaptive RISE: RMSE_T lossless %.4f mm, %d commands lost %.4f mm "
      "(%.2f×)\n",
      lossless.controllers[0].run.rmse_translation_mm, lost,
      lossy.controllers[0].run.rmse_translation_mm,
      lossy.controllers[0].run.rmse_translation_mm /
          lossless.controllers[0].run.rmse_translation_mm);
  EXPECT_LE(lossy.controllers[0].run.rmse_translation_mm,
            1.5 * lossless.controllers[0].run.rmse_translation_mm);
  EXPECT_GT(lost, 250);  // 2 % of 8 000 and four 40-cycle bursts
  // The main job's drive watchdog (150 cycles: a burst of 40 is held, not a fault).
  expect_same_as_in_process(
      lossy_path, 3, 100 + getpid() % 20,
      {.lost = lost,
       .graph_extra = "plant { hold_cycles: 150 }\nsupervisor { effort_deadline_cycles: 100 }"});
}

// Item 1 of issue 11 in a graph file: `plant { command_loss { … } }` replaces the scenario's
// model, and whole-cycle delays are reproduced exactly — a delayed command reaches the drives
// later and runs at its age unless a newer one came (as a late one does in realtime), the same
// in the lockstep cell as in-process, per sample.
TEST(DistributedCell, AGraphsDelayedAndLostCommandsAreReproducedInLockstep) {
  const std::string loss = "drop_probability: 0.02 delay_cycles: 3 delay_probability: 0.2 seed: 4";
  const auto base = pkm::scenarios::Scenario::load(kData + "/small_delta.pbtxt");
  const auto lossy = base.with_command_loss("test", loss);
  pkm::sim::CommandLoss model(lossy.sensors_and_drives().command_loss, 1.0 / lossy.rate_hz());
  const auto lossy_run = lossy.run(), lossless_run = base.run();
  int missed = 0;
  for (int k = 1; k < lossy_run.controllers[0].run.samples; ++k)
    missed += model.fate(k) != pkm::sim::CommandFate::kOnTime;
  EXPECT_GT(model.delayed_count(), 300);
  // The delays act: the run differs from the lossless one.
  EXPECT_NE(lossy_run.controllers[0].run.rmse_translation_mm,
            lossless_run.controllers[0].run.rmse_translation_mm);
  std::printf(
      "[figure] small_delta: %lld lost, %lld delayed 3 cycles; RMSE_T %.4f mm (lossless "
      "%.4f)\n",
      model.lost_count(), model.delayed_count(), lossy_run.controllers[0].run.rmse_translation_mm,
      lossless_run.controllers[0].run.rmse_translation_mm);
  expect_same_as_in_process(
      "small_delta.pbtxt", 3, 60 + getpid() % 20,
      {.lost = missed, .graph_extra = "plant { command_loss { " + loss + " } }"});
}

TEST(DistributedCell, DualVLockstepEqualsInProcess) {
  expect_same_as_in_process("small_dual_v.pbtxt", 4, 180 + getpid() % 20);
}

// Issue 29: one's own robot from a description file — a Delta with longer arms and forearms, a
// heavier plate and arms, other effort limits, written for this test — runs the main job's law
// (adaptive RISE) through the real processes, equal to the in-process run per sample.
TEST(DistributedCell, OnesOwnDeltaFromARobotFileEqualsInProcess) {
  const auto s = pkm::scenarios::Scenario::load(kData + "/small_my_delta.pbtxt");
  ASSERT_EQ(s.robot_name(), "my_delta");
  EXPECT_FALSE(
      pkm::robots::same_geometry(s.robot_description(), pkm::robots::robot_description("delta")));
  EXPECT_EQ(s.spec().robot_file(), kData + "/my_delta_robot.pbtxt");  // made absolute
  expect_same_as_in_process("small_my_delta.pbtxt", 3, private_domain(16));
}

// Issue 30: one's own law as a plugin (examples/controller_plugin's my_pd, built as a project
// outside the tree builds it) runs in the cell's controller node, through the real processes,
// equal to the in-process run (what `pkmctl sim` computes) per sample.
TEST(DistributedCell, APluginLawEqualsInProcess) {
  const std::string dir = ::testing::TempDir() + "/plugin_" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  std::string text =
      read_text(std::string(PKM_EXAMPLES_DIR) + "/controller_plugin/delta_my_pd.pbtxt");
  const std::string bare = "plugin: \"libmy_pd.so\"";
  ASSERT_NE(text.find(bare), std::string::npos);
  text.replace(text.find(bare), bare.size(), "plugin: \"" + my_pd_plugin() + "\"");
  std::ofstream(dir + "/delta_my_pd.pbtxt") << text;
  const auto s = pkm::scenarios::Scenario::load(dir + "/delta_my_pd.pbtxt");
  EXPECT_EQ(s.spec().controller(0).plugin(), my_pd_plugin());
  std::printf("[figure] the plugin: %s\n", my_pd_plugin().c_str());
  expect_same_as_in_process(dir + "/delta_my_pd.pbtxt", 3, private_domain(17));
}

// The backend of this run (PKM_DDS_BACKEND: the /cyclone twins) and the other one.
std::pair<std::string, std::string> this_and_other_backend() {
  const char* env = std::getenv("PKM_DDS_BACKEND");
  const bool cyclone = env && std::string(env) == "cyclone";
  return {cyclone ? "CYCLONE" : "FASTDDS", cyclone ? "FASTDDS" : "CYCLONE"};
}

// Issue 12, mixed vendors: the plant and the supervisor on one DDS implementation, the
// controller, the trajectory and the logger on the other (Fast DDS run: plant and supervisor on
// Cyclone; the /cyclone twin: the reverse). RTPS between them; the run equals the in-process one
// per sample and the logger decodes every topic.
TEST(DistributedCell, MixedVendorsInOneGraphEqualInProcess) {
  const auto [home, other] = this_and_other_backend();
  std::printf("[figure] plant_server, supervisor on %s; controller, trajectory, logger on %s\n",
              other.c_str(), home.c_str());
  expect_same_as_in_process(
      "small_delta.pbtxt", 3, 40 + getpid() % 20,
      {.watch_loopback = true,
       .graph_extra = "node { name: \"plant_server\" kind: PLANT_SERVER backend: " + other +
                      " }\n"
                      "node { name: \"supervisor\" kind: SUPERVISOR backend: " +
                      other +
                      " }\n"
                      "node { name: \"controller\" kind: CONTROLLER backend: " +
                      home +
                      " }\n"
                      "node { name: \"trajectory\" kind: TRAJECTORY backend: " +
                      home +
                      " }\n"
                      "node { name: \"logger\" kind: LOGGER backend: " +
                      home + " }\n"});
}

// Issue 14: the main job's Delta with DDS Security on every participant (authentication,
// access control, signed and encrypted topics; one vendor per run: this one's) equals the
// in-process run per sample, its recording complete.
TEST(DistributedCell, ASecureCellEqualsInProcess) {
  expect_same_as_in_process("small_delta.pbtxt", 3, 100 + getpid() % 20, {.secure = true});
}

// What pkm_intruder (tests/intruder.cc) said of one topic: {written, matched readers at most}, or
// {-1, -1} when its DDS refused the writer ("<topic>: refused: …").
std::pair<long long, int> intruder_figures(const std::string& output, const std::string& topic) {
  const auto at = output.find("\n" + topic + ": ");
  const std::string line =
      output.substr(at + 1, output.find('\n', at + 1) - at - 1);  // at = npos: from the start
  long long written = -1;
  int matched = -1;
  if (std::sscanf(line.c_str(), (topic + ": wrote %lld, matched readers at most %d").c_str(),
                  &written, &matched) != 2)
    return {-1, -1};
  return {written, matched};
}

// The intruder's files for a valid identity with forged permissions, in DIR/intruder_pki: the
// logger's certificate and key (stolen from the cell's PKI in DIR/pki: an identity the cell's CA
// issued), and permissions to write every topic, signed — as its governance is — by a permissions
// CA of its own (another `pkmctl security init` of the graph).
std::string forge_permissions(const std::string& graph, const std::string& dir) {
  namespace fs = std::filesystem;
  const std::string real = dir + "/pki", own = dir + "/forged", mine = dir + "/intruder_pki";
  fs::remove_all(own);
  fs::remove_all(mine);
  const std::string init = run(std::string(PKMCTL) + " security init " + graph + " --out " + own +
                               " 2>&1; echo exit $?");
  EXPECT_NE(init.find("exit 0"), std::string::npos) << init;
  fs::create_directories(mine + "/logger");
  fs::copy_file(real + "/identity_ca.pem", mine + "/identity_ca.pem");
  fs::copy_file(own + "/permissions_ca.pem", mine + "/permissions_ca.pem");
  fs::copy_file(own + "/governance.p7s", mine + "/governance.p7s");
  for (const char* f : {"/cert.pem", "/key.pem"})
    fs::copy_file(real + "/logger" + f, mine + "/logger" + f);
  std::string text = read_text(real + "/logger/permissions.xml");
  const auto from = text.find("<publish>"), to = text.find("</publish>");
  EXPECT_NE(to, std::string::npos) << text;
  text.replace(from, to - from, "<publish><topics><topic>*</topic></topics>");
  std::ofstream(mine + "/logger/permissions.xml") << text;
  const std::string sign =
      run("openssl smime -sign -text -in " + mine + "/logger/permissions.xml -out " + mine +
          "/logger/permissions.p7s -signer " + own + "/permissions_ca.pem -inkey " + own +
          "/permissions_ca.key 2>&1; echo exit $?");
  EXPECT_NE(sign.find("exit 0"), std::string::npos) << sign;
  return mine;
}

// The events of one reason in a recording.
std::vector<pkm::msg::Event> recorded_events(const std::string& path,
                                             pkm::msg::EventReason reason) {
  std::vector<pkm::msg::Event> out;
  const auto c = pkm::recording::read_mcap(path);
  for (const auto& m : c.messages)
    if (pkm::msg::Event e; c.channels.at(m.channel_id).topic.ends_with("/events") &&
                           pkm::runtime::deserialize(m.data.data(), m.data.size(), e) &&
                           e.reason() == reason)
      out.push_back(e);
  return out;
}

// Issue 14, intruders. Beside a secure cell, from before its start to its end, three
// participants publish at the loop's rate what would take its robot over (tests/intruder.cc: a
// command for every cycle and an effort under the active controller's id, both pushing every
// joint at 5 N·m, fake states and setpoints, and a stop request for every node every 10 ms):
//  - one without a certificate (a plain participant);
//  - one with a valid identity — the logger's certificate and key — and forged permissions to
//    write everything, signed by a permissions CA of its own;
//  - one with the logger's identity and its real permissions: its own DDS refuses it every such
//    writer.
// None of them matches a reader of the cell, the run equals the in-process run per sample (none
// of their samples applied, no stop). Each node records the participant its DDS refused (events,
// REASON_SECURITY_REFUSED): the forged identity (a participant without DDS Security is ignored,
// unreported, by both vendors). The first intruder beside the same cell without security stops
// it: the attack is real.
TEST(DistributedCell, IntrudersWithoutACertificateOrPermissionChangeNothingInASecureCell) {
  std::vector<std::string> said;
  const std::string intruder = std::string(PKM_INTRUDER);
  std::string dir_of_run;
  expect_same_as_in_process(
      "small_delta.pbtxt", 3, 140 + getpid() % 20,
      {.secure = true,
       .security_init = "--encrypt-loop",  // the default's loop is only signed: both are run
       .alongside =
           [&](const std::string& graph, const std::string& dir) {
             dir_of_run = dir;
             const std::string forged = forge_permissions(graph, dir);
             const std::string base =
                 "timeout 200 " + intruder + " --graph " + graph + " --until " + dir + "/cell_done";
             return std::vector<std::string>{
                 base + " 2>" + dir + "/intruder_plain.log",
                 base + " --pki " + forged + " --as logger 2>" + dir + "/intruder_forged.log",
                 base + " --pki " + dir + "/pki --as logger 2>" + dir + "/intruder_honest.log"};
           },
       .alongside_output = &said});
  ASSERT_EQ(said.size(), 3u);
  const char* kinds[] = {"no certificate", "forged permissions", "its own permissions"};
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(kinds[i]);
    std::printf("[figure] intruder with %s:\n%s", kinds[i], said[i].c_str());
    for (const char* topic : {"command", "effort", "state", "setpoint", "request"}) {
      const auto [written, matched] = intruder_figures(said[i], topic);
      if (i < 2) {  // published the whole run, at 1 kHz (requests at 100 Hz), and no one heard
        EXPECT_GT(written, std::string(topic) == "request" ? 20 : 200) << topic << ":\n" << said[i];
        EXPECT_EQ(matched, 0) << topic << ":\n" << said[i];
      } else {  // refused by its own DDS Security: not permitted
        EXPECT_NE(said[i].find(std::string(topic) + ": refused: "), std::string::npos) << said[i];
      }
    }
  }
  const auto refused = recorded_events(dir_of_run + "/run.mcap", pkm::msg::REASON_SECURITY_REFUSED);
  std::set<std::string> who;
  for (const auto& e : refused) who.insert(e.node().c_str());
  std::printf("[figure] %zu refusals on record, from %zu nodes%s\n", refused.size(), who.size(),
              refused.empty() ? "" : (": " + std::string(refused[0].text().c_str())).c_str());
  // Every node of the cell refused the forged identity, and says so (Fast DDS: its callback;
  // Cyclone: its log).
  EXPECT_EQ(who.size(), 5u);

  // The control: the intruder without a certificate beside the same cell without security.
  const std::string dir = test_dir("intruder_plain_cell");
  const std::string graph =
      write_graph(dir, kData + "/small_delta.pbtxt", private_domain(13), "intruded/");
  std::vector<Process> cell;
  cell.emplace_back(intruder + " --graph " + graph + " --until " + dir + "/done",
                    dir + "/intruder.log");
  for (const std::string program :
       {"trajectory", "controller", "supervisor", "logger", "plant_server"})
    cell.emplace_back(pkm::cell::testing::program(program) + " --graph " + graph +
                          (program == "logger" ? " --record " + dir + "/run.mcap" : ""),
                      dir + "/" + program + ".log");
  bool stopped = false;
  for (int i = 0; i < 300 && !stopped; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    stopped = read_text(dir + "/supervisor.log").find("operator stop, category 1 (intruder)") !=
              std::string::npos;
  }
  EXPECT_TRUE(stopped) << read_text(dir + "/supervisor.log");
  std::ofstream(dir + "/done") << "";
  std::printf("[figure] without security, the intruder stopped the cell: %d\n", stopped);
}

// How many efforts the supervisor refused as foreign (its log's summary line), -1 if not said.
long long foreign_refused(const std::string& dir) {
  const std::string log = read_text(dir + "/supervisor.log");
  const auto at = log.rfind(", foreign ");
  return at == std::string::npos ? -1 : std::atoll(log.c_str() + at + 10);
}

// The efforts a recording holds as refused for coming from another writer than their id's.
long long foreign_rejections(const std::string& path) {
  long long refused = 0;
  const auto c = pkm::recording::read_mcap(path);
  for (const auto& m : c.messages)
    if (pkm::msg::Rejection r; c.channels.at(m.channel_id).topic.ends_with("/rejections") &&
                               pkm::runtime::deserialize(m.data.data(), m.data.size(), r) &&
                               std::string(r.check().c_str()) == "foreign_writer")
      ++refused;
  return refused;
}

// Issue 26: a plain cell (no DDS Security) where another process claims the active
// controller's id once the run is under way (tests/intruder.cc --answer-states 50: an in-limit,
// ready effort under that id for every state from cycle 50 on, as soon as the state is out —
// before the genuine controller's, on this host). The supervisor accepts each id from its own
// writer only: the run equals the in-process run per sample, and every intruding effort is on
// record as refused (foreign_writer), with events but no stop. Before the binding such an
// intruder ended the main job in a workspace trip.
TEST(DistributedCell, AnotherProcessUnderTheActiveIdIsRefusedAndTheRunIsUndisturbed) {
  std::vector<std::string> said;
  std::string dir_of_run;
  expect_same_as_in_process("small_delta.pbtxt", 3, 160 + getpid() % 20,
                            {.alongside =
                                 [&](const std::string& graph, const std::string& dir) {
                                   dir_of_run = dir;
                                   return std::vector<std::string>{
                                       "timeout 200 " + std::string(PKM_INTRUDER) + " --graph " +
                                       graph + " --until " + dir + "/cell_done --answer-states 50"};
                                 },
                             .alongside_output = &said});
  ASSERT_EQ(said.size(), 1u);
  const auto [written, matched] = intruder_figures(said[0], "effort");
  std::printf("[figure] intruder: %s", said[0].c_str());
  EXPECT_GT(written, 1000) << said[0];
  EXPECT_GE(matched, 1) << said[0] << "the supervisor heard it";
  const long long refused = foreign_rejections(dir_of_run + "/run.mcap");
  const auto events = recorded_events(dir_of_run + "/run.mcap", pkm::msg::REASON_FOREIGN_WRITER);
  std::printf("[figure] %lld intruding efforts refused on record, %zu events%s\n", refused,
              events.size(), events.empty() ? "" : (": " + std::string(events[0].text())).c_str());
  // Every one that reached the supervisor is refused and on record. `effort` is a reliable
  // keep-last-1 topic (the newest sample is what matters): DDS need not deliver every one.
  EXPECT_EQ(refused, foreign_refused(dir_of_run)) << "refusals lost from the record";
  EXPECT_GE(refused, written / 2);
  EXPECT_LE(refused, written);
  ASSERT_FALSE(events.empty());
  for (const auto& e : events) EXPECT_EQ(e.stop(), pkm::msg::STOP_NONE) << e.text();
}

// Issue 26, in a secure cell: DDS Security's permissions are per topic, so an identity allowed to
// write `effort` — here the controller's own, stolen: its certificate and key — may write under
// any controller id. The writer binding refuses it all the same while the genuine controller
// runs: the run equals the in-process run per sample.
TEST(DistributedCell, AStolenControllerKeyUnderTheActiveIdIsRefusedInASecureCell) {
  std::vector<std::string> said;
  std::string dir_of_run;
  expect_same_as_in_process(
      "small_delta.pbtxt", 3, 180 + getpid() % 20,
      {.secure = true,
       .alongside =
           [&](const std::string& graph, const std::string& dir) {
             dir_of_run = dir;
             return std::vector<std::string>{
                 "timeout 200 " + std::string(PKM_INTRUDER) + " --graph " + graph + " --until " +
                 dir + "/cell_done --answer-states 50 --pki " + dir + "/pki --as controller"};
           },
       .alongside_output = &said});
  ASSERT_EQ(said.size(), 1u);
  const auto [written, matched] = intruder_figures(said[0], "effort");
  std::printf("[figure] intruder with the controller's key: %s", said[0].c_str());
  EXPECT_GT(written, 1000) << said[0];
  EXPECT_GE(matched, 1) << said[0] << "its permissions let it write efforts";
  // Every one that reached the supervisor is refused and on record (under the suite's load, 1701
  // of 2314 written were on record once; alone, nearly all: see foreign_refused).
  const long long refused = foreign_rejections(dir_of_run + "/run.mcap");
  std::printf("[figure] refused on record %lld, by the supervisor %lld\n", refused,
              foreign_refused(dir_of_run));
  EXPECT_EQ(refused, foreign_refused(dir_of_run)) << "refusals lost from the record";
  EXPECT_GE(refused, written / 2);
}

// Issue 26: the same process from before the start (it answers state 0 under the active id,
// again every 10 ms while the plant waits): two writers under one id at the start gate. The cell
// does not start — no command with torque reaches the plant — and the supervisor names both
// participants in an event.
TEST(DistributedCell, TwoWritersUnderOneIdAtTheStartAndTheCellDoesNotStart) {
  const std::string dir = test_dir("writer_conflict");
  const std::string graph =
      write_graph(dir, kData + "/small_delta.pbtxt", private_domain(14), "conflict/",
                  // ≥ 4 s of torque-off cycles: the participants are named (by discovery, in
                  // ≈ 0.1–0.5 s) and recorded well before the run ends
                  "plant { lockstep_max_rate_hz: 600 }\n");
  std::vector<Process> cell;
  cell.emplace_back(std::string(PKM_INTRUDER) + " --graph " + graph + " --until " + dir +
                        "/done --answer-states 0",
                    dir + "/intruder.log");
  auto start = [&](const std::string& program) {
    cell.emplace_back("timeout 150 " + pkm::cell::testing::program(program) + " --graph " + graph +
                          (program == "logger" ? " --record " + dir + "/run.mcap" : ""),
                      dir + "/" + program + ".log");
  };
  // The intruder is there before the cell: the supervisor has matched its writer before the
  // controller's exists (on a loaded host discovery may take longer than the start: then it is
  // an intruder after the start, the other test).
  start("supervisor");
  bool heard = false;
  for (int i = 0; i < 200 && !heard; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    heard = read_text(dir + "/supervisor.log").find("/effort (1)") != std::string::npos;
  }
  ASSERT_TRUE(heard) << read_text(dir + "/supervisor.log");
  for (const std::string program : {"trajectory", "controller", "logger", "plant_server"})
    start(program);
  for (std::size_t i = 1; i < cell.size(); ++i) (void)cell[i].wait();
  std::ofstream(dir + "/done") << "";
  (void)cell[0].wait();
  const auto events = recorded_events(dir + "/run.mcap", pkm::msg::REASON_FOREIGN_WRITER);
  bool refused_start = false, intruder_named = false, controller_named = false;
  for (const auto& e : events) {
    const std::string text = e.text().c_str();
    refused_start |=
        e.stop() == pkm::msg::STOP_CAT0 && text.find("does not start") != std::string::npos;
    intruder_named |= text.find("written by participant 'intruder' (") != std::string::npos;
    controller_named |= text.find(
                            "written by participant 'controller' (pkm-cell node controller "
                            "on host ") != std::string::npos;
    std::printf("[figure] event: %s\n", text.c_str());
  }
  EXPECT_TRUE(refused_start) << read_text(dir + "/supervisor.log");
  EXPECT_TRUE(intruder_named && controller_named) << read_text(dir + "/supervisor.log");
  long long commands = 0, with_torque = 0;
  const auto c = pkm::recording::read_mcap(dir + "/run.mcap");
  for (const auto& m : c.messages)
    if (pkm::msg::Command k; c.channels.at(m.channel_id).topic.ends_with("/command") &&
                             pkm::runtime::deserialize(m.data.data(), m.data.size(), k)) {
      ++commands;
      with_torque += k.mode() == pkm::msg::MODE_RUN;
    }
  std::printf("[figure] %lld commands on record, %lld with torque\n", commands, with_torque);
  EXPECT_GT(commands, 0);
  EXPECT_EQ(with_torque, 0) << "the cell started";
}

// Issue 26, failing closed: in a secure cell the supervisor binds each controller id to its node's
// identity from the node's certificate; without it on its host, it does not start (exit 2),
// naming the controller and the file.
TEST(DistributedCell, ASecureSupervisorWithoutAControllersCertificateRefusesToStart) {
  const std::string dir = test_dir("no_controller_cert");
  const std::string graph = write_graph(dir, kData + "/small_delta.pbtxt", private_domain(15),
                                        "no_cert/", "", "security: \"pki\"");
  const std::string pki = (std::filesystem::path(dir) / "pki").lexically_normal().string();
  std::filesystem::remove_all(pki);
  ASSERT_NE(run(std::string(PKMCTL) + " security init " + graph + " --out " + pki +
                " >/dev/null 2>&1; echo exit $?")
                .find("exit 0"),
            std::string::npos);
  std::filesystem::remove(pki + "/controller/cert.pem");
  const std::string out =
      run("timeout 20 " + program("supervisor") + " --graph " + graph + " 2>&1; echo exit $?");
  EXPECT_NE(out.find("exit 2"), std::string::npos) << out;
  EXPECT_NE(out.find("bad supervisor configuration: controller 'c0': DDS Security: " + pki +
                     "/controller/cert.pem: no such file"),
            std::string::npos)
      << out;
}

// Issue 14, a clear refusal: a node whose DDS Security files are missing, expired, not issued by
// the cell's identity CA, or whose key is not its certificate's exits (2) with one line naming the
// file and why — before the vendor sees them (each vendor alone logs something of its own, or
// nothing, and fails to create the participant).
TEST(DistributedCell, ANodeWithABadCertificateRefusesToStartNamingTheFileAndWhy) {
  const std::string dir = test_dir("bad_certificates");
  const std::string graph = write_graph(dir, kData + "/small_delta.pbtxt", private_domain(11),
                                        "bad_certs/", "", "security: \"pki\"");
  // As the nodes name it: the graph's folder, normalised.
  const std::string pki = (std::filesystem::path(dir) / "pki").lexically_normal().string(),
                    own = pki + "/controller";
  ASSERT_NE(run(std::string(PKMCTL) + " security init " + graph + " --out " + pki +
                " >/dev/null 2>&1; echo exit $?")
                .find("exit 0"),
            std::string::npos);
  auto start = [&] {  // the controller node alone: its participant is made first
    return run("timeout 20 " + program("controller") + " --graph " + graph + " 2>&1; echo exit $?");
  };
  auto expect_refusal = [&](const std::string& out, const std::string& file,
                            const std::string& why) {
    EXPECT_NE(out.find("exit 2"), std::string::npos) << out;
    EXPECT_NE(out.find("DDS Security: " + file + ": " + why), std::string::npos) << out;
  };
  auto save = [&](const std::string& f) { std::filesystem::copy_file(f, f + ".good"); };
  auto restore = [&](const std::string& f) {
    std::filesystem::copy_file(f + ".good", f, std::filesystem::copy_options::overwrite_existing);
  };
  for (const char* f : {"/cert.pem", "/key.pem", "/permissions.p7s"}) save(own + f);
  // Missing.
  std::filesystem::remove(own + "/cert.pem");
  expect_refusal(start(), own + "/cert.pem", "no such file");
  restore(own + "/cert.pem");
  // Another identity's key.
  std::filesystem::copy_file(pki + "/logger/key.pem", own + "/key.pem",
                             std::filesystem::copy_options::overwrite_existing);
  expect_refusal(start(), own + "/key.pem", "is not the key of " + own + "/cert.pem");
  restore(own + "/key.pem");
  // Issued by another CA (the permissions CA signs documents, not identities).
  const std::string openssl = "cd " + own + " && openssl ";
  ASSERT_NE(
      run(openssl + "req -new -key key.pem -subj /CN=x -out x.csr && " + "openssl x509 -req " +
          "-in x.csr -CA ../permissions_ca.pem -CAkey ../permissions_ca.key -set_serial 7 " +
          "-days 30 -out cert.pem 2>&1; echo exit $?")
          .find("exit 0"),
      std::string::npos);
  expect_refusal(start(), own + "/cert.pem", "not issued by " + pki + "/identity_ca.pem");
  // Expired: issued by the identity CA for a day in 2020 (`openssl ca`, which takes dates).
  std::ofstream(own + "/ca.cnf") << "[ca]\ndefault_ca = d\n[d]\ndatabase = index.txt\n"
                                    "new_certs_dir = .\nserial = serial\ndefault_md = sha256\n"
                                    "policy = p\n[p]\ncommonName = supplied\n";
  ASSERT_NE(run(openssl + "req -new -key key.pem -subj /CN=bad_certs.controller -out e.csr && " +
                "touch index.txt && echo 1000 > serial && openssl ca -batch -notext -config " +
                "ca.cnf -cert ../identity_ca.pem -keyfile ../identity_ca.key -in e.csr -out " +
                "cert.pem -startdate 20200101000000Z -enddate 20200102000000Z 2>&1; echo exit $?")
                .find("exit 0"),
            std::string::npos);
  expect_refusal(start(), own + "/cert.pem", "expired on Jan  2 00:00:00 2020 GMT");
  restore(own + "/cert.pem");
  // Permissions signed by someone else (the identity CA).
  ASSERT_NE(run(openssl + "smime -sign -text -in permissions.xml -out permissions.p7s -signer " +
                "../identity_ca.pem -inkey ../identity_ca.key 2>&1; echo exit $?")
                .find("exit 0"),
            std::string::npos);
  expect_refusal(start(), own + "/permissions.p7s",
                 "its signature does not verify against " + pki + "/permissions_ca.pem");
}

std::mutex launch_mutex;

// The three-host graph's placement: the drives' host (plant_server and supervisor), the
// controller's, and the trajectory's and logger's.
const std::map<std::string, std::string> kThreeHostPlacement = {{"plant_server", "a"},
                                                                {"supervisor", "a"},
                                                                {"controller", "b"},
                                                                {"trajectory", "c"},
                                                                {"logger", "c"}};

std::string three_host_graph_text(const NetnsHosts& hosts, const std::string& extra_node = {}) {
  std::string text;
  for (const std::string h : {"a", "b", "c"})
    text +=
        "host { name: \"" + h + "\" address: \"" + hosts.address(h) + "\" interface: \"cell0\" }\n";
  for (const auto& [program, host] : kThreeHostPlacement) {
    std::string kind = program == "plant_server" ? "PLANT_SERVER" : program;
    std::transform(kind.begin(), kind.end(), kind.begin(), ::toupper);
    text += "node { name: \"" + program + "\" kind: " + kind + " host: \"" + host + "\"" +
            (program == "controller" ? extra_node : "") + " }\n";
  }
  return text;
}

// Issue 12, several machines: the whole graph across three hosts — network namespaces this test
// makes, joined only to one another — in lockstep, equal to the in-process run per sample; every
// RTPS packet on every host's interface is between the hosts' addresses.
TEST(MultiHostCell, ThreeHostsInLockstepEqualInProcessAndTalkOnlyToOneAnother) {
  NetnsHosts hosts({"a", "b", "c"});
  ASSERT_TRUE(hosts.ok()) << hosts.why();
  const std::set<std::string> addresses = {hosts.address("a"), hosts.address("b"),
                                           hosts.address("c")};
  for (const std::string h : {"a", "b", "c"}) {
    // The cell network is all a host can reach.
    EXPECT_EQ(hosts.routes(h),
              "10.77.0.0/24 dev cell0 proto kernel scope link src " + hosts.address(h) + " \n");
    std::printf("[figure] host %s: namespace %s, address %s:", h.c_str(), hosts.ns(h).c_str(),
                hosts.address(h).c_str());
    for (const auto& [program, host] : kThreeHostPlacement)
      if (host == h) std::printf(" %s", program.c_str());
    std::printf("\n");
  }
  const std::string dir = test_dir("three_hosts");
  hosts.start_captures(dir);
  expect_same_as_in_process(
      "small_delta.pbtxt", 3, 20 + getpid() % 20,
      {.graph_extra = three_host_graph_text(hosts), .on_host = [&](const std::string& program) {
         return hosts.exec(kThreeHostPlacement.at(program));
       }});
  for (const auto& [h, c] : hosts.finish_captures()) {
    std::printf("[figure] host %s (%s): %d RTPS packets on cell0, %d sent, %d received\n",
                h.c_str(), hosts.address(h).c_str(), c.packets, c.sent, c.received);
    EXPECT_GT(c.sent, 100) << h;
    EXPECT_GT(c.received, 100) << h;
    for (const auto& a : c.sources) EXPECT_TRUE(addresses.count(a)) << h << ": from " << a;
    for (const auto& a : c.destinations) EXPECT_TRUE(addresses.count(a)) << h << ": to " << a;
  }
}

// `pkmctl launch GRAPH --host H` on each of the three hosts starts that host's nodes and joins the
// others: all three finish ok with the plant's one result (its RMSE_T to the last digit).
TEST(MultiHostCell, EachHostsLaunchStartsItsPartAndJoinsTheRest) {
  NetnsHosts hosts({"a", "b", "c"});
  ASSERT_TRUE(hosts.ok()) << hosts.why();
  const std::string dir = test_dir("three_launches");
  const std::string graph = write_graph(dir, kData + "/small_delta.pbtxt", 30 + getpid() % 20, "l/",
                                        three_host_graph_text(hosts));
  std::map<std::string, std::string> out;
  std::map<std::string, int> status;
  std::vector<std::thread> launches;
  for (const std::string h : {"a", "b", "c"})
    launches.emplace_back([&, h] {
      const std::string o =
          run("cd " + dir + " && timeout 120 " + hosts.exec(h) + PKMCTL + " launch " + graph +
              " --host " + h + " --json 2>&1; echo \"exit $?\"");
      std::lock_guard<std::mutex> lock(launch_mutex);
      out[h] = o;
    });
  for (auto& t : launches) t.join();
  const auto reference = pkm::scenarios::Graph::load(graph).scenario().run();
  for (const auto& [h, o] : out) {
    SCOPED_TRACE("host " + h);
    EXPECT_NE(o.find("exit 0"), std::string::npos) << o;
    const auto report = pkm_test::launch_report(o);
    ASSERT_TRUE(report.is_object()) << o;
    // Every host reports the plant's result, wherever the plant runs (a typed message).
    EXPECT_EQ(report["plant"]["rmse_translation_mm"].get<double>(),
              reference.controllers[0].run.rmse_translation_mm)
        << o;
    for (const auto& [program, host] : kThreeHostPlacement) {
      const auto n = pkm_test::node_of(report, program);
      EXPECT_EQ(n.is_object() && n["exit"] == 0, host == h)
          << program << " runs on host " << host << " only:\n"
          << o;
    }
  }
}

// kill -9 of the logger mid-run leaves a file whose complete chunks all decode, and `pkmctl
// recover` indexes it.
TEST(DistributedCell, KilledLoggerLeavesAReadableRecording) {
  const std::string dir = ::testing::TempDir() + "/cell_kill_" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  const std::string common =
      " --graph " + write_graph(dir, kData + "/../../files/exp5_delta_rise_vs_adaptive_rise.pbtxt",
                                120 + getpid() % 20, "k/",
                                // ≥ 5 s: the kill at 2.5 s comes mid-run however fast lockstep is
                                "plant { lockstep_max_rate_hz: 4000 }");
  std::vector<std::thread> nodes;
  for (const char* node : {"trajectory", "controller", "supervisor", "plant_server"})
    nodes.emplace_back([=] { run("timeout 8 " + program(node) + common + " >/dev/null 2>&1"); });
  const std::string logger = program("logger") + " --record " + dir + "/killed.mcap" + common;
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", ("exec " + logger + " >/dev/null 2>&1").c_str(), nullptr);
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  for (auto& t : nodes) t.join();
  const std::string file = dir + "/killed.mcap";
  check_recording(file, /*complete=*/false, 100);
  const auto before = pkm::recording::read_mcap(file);
  EXPECT_FALSE(pkm::recording::check_index(file).ok);
  // Issue 31: `pkmctl recover` writes its summary; then it reads as an indexed reader reads.
  const std::string out = run(std::string(PKMCTL) + " recover " + file + " --json");
  EXPECT_NE(out.find("\"indexed\":true"), std::string::npos) << out;
  const auto check = pkm::recording::check_index(file);
  EXPECT_TRUE(check.ok) << check.error;
  EXPECT_EQ(check.messages, before.messages.size());
  check_recording(file, /*complete=*/true, 100);
}

// A controller configured for ARROW joins a Delta cell: it must refuse the Delta's setpoints and
// states (and say so), never answering them; the plant, whose controller never holds its
// setpoints, never starts and applies no effort.
TEST(DistributedCell, WrongRobotControllerIsDetectedAndReported) {
  const std::string dir = ::testing::TempDir() + "/cell_wrong_" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  const int domain = 140 + getpid() % 20;
  std::filesystem::create_directories(dir + "/arrow");
  const std::string delta =
      " --graph " + write_graph(dir, kData + "/small_delta.pbtxt", domain, "w/");
  const std::string arrow =
      " --graph " + write_graph(dir + "/arrow",
                                kData + "/../../files/exp9_arrow_l1_vs_l1_adaptive_ff.pbtxt",
                                domain, "w/");
  std::vector<std::thread> nodes;
  std::string plant_output;
  nodes.emplace_back([&] { run("timeout 6 " + program("trajectory") + delta + " 2>/dev/null"); });
  nodes.emplace_back([&] { run("timeout 6 " + program("supervisor") + delta + " 2>/dev/null"); });
  nodes.emplace_back(
      [&] { run("timeout 6 " + program("controller") + arrow + " 2>" + dir + "/controller.log"); });
  nodes.emplace_back([&] {
    plant_output =
        run("timeout 6 " + program("plant_server") + " --state-readers 2" + delta + " 2>/dev/null");
  });
  for (auto& t : nodes) t.join();
  const std::string log = run("cat " + dir + "/controller.log");
  EXPECT_NE(log.find("refusing setpoints from another robot"), std::string::npos) << log;
  EXPECT_NE(log.find("this controller is for arrow"), std::string::npos) << log;
  EXPECT_NE(plant_output.find("\"samples\": 0"), std::string::npos)
      << plant_output;  // nothing applied
}

}  // namespace
