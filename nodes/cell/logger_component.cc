// logger: records every topic of the cell (cell::Recorder: loop, status, events, rejections,
// results, resumes, requests, replies) to an indexed MCAP file in zstd chunks (the graph's
// logger.compression), each written when it holds 1 MiB or is logger.chunk_seconds old (checked
// every 50 ms), so that a killed logger leaves a file readable up to its last chunk (`pkmctl
// recover` indexes it) — or, with logger.max_file_bytes or max_file_seconds, to a series of
// complete files (recording::McapSeries), so that a cell that stays up all day never writes one
// unbounded file. Counts sequence gaps of the state stream.
#include <cmath>
#include <cstdio>

#include <pkm/msg/pkm_msgs.h>

#include <unistd.h>
#include "cell_components.h"

#include <google/protobuf/text_format.h>

#include "pkm/layout.h"
#include "pkm/recording/mcap_series.h"
#include "pkm/recording/run_metadata.h"
#include "pkm/robots/robot_file.h"
#include "recorder.h"

using namespace pkm;
using namespace std::chrono_literals;

namespace {

recording::SplitPolicy split_policy(const config::LoggerSpec& spec) {
  return {.max_bytes = spec.max_file_bytes(), .max_seconds = spec.max_file_seconds()};
}

recording::McapOptions chunk_options(const config::LoggerSpec& spec) {
  recording::McapOptions o;
  if (spec.compression() == config::COMPRESSION_NONE) o.compression = recording::Compression::kNone;
  if (spec.compression_level() != 0) o.zstd_level = spec.compression_level();
  if (spec.chunk_seconds() > 0)
    o.chunk_age = std::chrono::milliseconds(std::lround(spec.chunk_seconds() * 1000));
  return o;
}

// {"messages": N, "state_gaps": G, "repeats_dropped": R, "files": ["…", …]}: what pkmctl and
// the tests read.
void print_result(const recording::McapSeries& writer, const cell::Recorder& recorder) {
  std::string files;
  for (const auto& f : writer.files()) files += (files.empty() ? "\"" : ", \"") + f.string() + "\"";
  std::printf(
      "{\"messages\": %llu, \"state_gaps\": %lld, \"repeats_dropped\": %lld, \"files\": [%s]}\n",
      static_cast<unsigned long long>(writer.messages()), recorder.state_gaps(),
      recorder.repeats_dropped(), files.c_str());
}

// What the recording says about its run (run_metadata.h): enough for a report from the file alone.
recording::RunMetadata run_metadata(const cell::Node& node) {
  recording::RunMetadata m;
  const auto& graph = node.graph();
  const auto robot = node.scenario().robot();
  m.version = layout::version();
  m.graph_name = graph.name();
  m.graph_file = graph.path().string();
  google::protobuf::TextFormat::PrintToString(graph.spec(), &m.graph_text);
  m.robot = node.scenario().robot_name();
  for (const auto axis : robot.description().axes)
    m.axes.emplace_back(recording::kAxisNames[static_cast<int>(axis)]);
  for (int j = 0; j < robot.home_pose().size(); ++j) m.home.push_back(robot.home_pose()[j]);
  for (const auto& chain : robot.description().chains)
    m.actuator_kinds.emplace_back(chain.kind == robots::ActuatorKind::kRotary ? "rotary"
                                                                              : "linear");
  m.redundant = robot.is_redundant();
  m.robot_text = robots::to_robot_text(robot.description());
  m.internal_force_norm_max = graph.spec().supervisor().internal_force_norm_max();
  m.rate_hz = 1.0 / node.dt();
  m.mode = graph.realtime() ? "realtime" : "lockstep";
  for (const auto& c : graph.nodes_of(config::CONTROLLER)) {
    try {  // the law's estimate names (a plugin that does not load here: none)
      const auto law = node.scenario().make_law(c.controller);
      for (const auto& d : law->diagnostics()) m.estimate_names[c.controller_id].push_back(d.name);
    } catch (const std::exception&) {
    }
  }
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  m.host = host;
  return m;
}

}  // namespace

static int run_logger(cell::Node& node) {
  auto& log = node.log();
  auto& loop = node.loop();
  const int samples = node.samples();
  std::string path = node.options().record;
  if (path.empty()) path = node.graph().spec().logger().path();
  if (path.empty()) path = "run.mcap";
  const auto& spec = node.graph().spec().logger();
  recording::McapSeries writer(path, "pkm-cell", "pkm-cell logger", split_policy(spec),
                               chunk_options(spec));
  writer.add_metadata(recording::kRunMetadataName, run_metadata(node).to_map());
  cell::Recorder recorder(node.participant(), loop, writer);
  writer.flush();
  auto last_flush = std::chrono::steady_clock::now();
  log.info("cycle 0: recording to {}", writer.files().back().string());
  // Recording once every writer of the loop is matched on this side too (the plant waits for
  // it): a writer of another vendor may match our reader before our reader knows it, and its
  // best-effort states until then are lost — measured once: the first 885 of 2 401 states.
  const auto& graph = node.graph();
  const auto count = [&](config::NodeKind kind) {
    return static_cast<int>(graph.nodes_of(kind).size());
  };
  auto matched_all = [&] {
    return recorder.matched("state") >= count(config::PLANT_SERVER) &&
           recorder.matched("command") >= count(config::SUPERVISOR) &&
           recorder.matched("effort") >= count(config::CONTROLLER) &&
           recorder.matched("setpoint") >= count(config::TRAJECTORY);
  };
  bool recording = false;
  node.set_state(msg::NODE_STARTING, "matching the loop's writers");
  while (!loop.stopped() && recorder.last_state() < samples) {
    if (!recording && matched_all()) {
      recording = true;
      node.set_state(msg::NODE_RUNNING, path);
      log.info("cycle {}: every writer of the loop matched: recording", recorder.last_state() + 1);
    }
    loop.wait(20ms);
    const std::size_t files = writer.files().size();
    recorder.take_all();
    if (writer.files().size() > files)
      log.info("cycle {}: recording continues in {}", recorder.last_state(),
               writer.files().back().string());
    node.set_cycle(static_cast<std::uint64_t>(recorder.last_state() + 1), recorder.last_state());
    (void)node.poll();
    if (std::chrono::steady_clock::now() - last_flush > 50ms) {
      writer.flush();
      last_flush = std::chrono::steady_clock::now();
    }
  }
  node.set_state(msg::NODE_STOPPED, std::to_string(writer.messages()) + " messages");
  // The nodes' final status, events and result arrive after the last state: take them too.
  const auto until = std::chrono::steady_clock::now() + 300ms;
  while (std::chrono::steady_clock::now() < until && !loop.stopped()) {
    loop.wait(20ms);
    recorder.take_all();
    (void)node.poll();
  }
  writer.finish();
  print_result(writer, recorder);
  log.info(
      "cycle {}: done, {} messages in {} file(s), {} state gaps, {} repeated deliveries "
      "not recorded",
      recorder.last_state(), writer.messages(), writer.files().size(), recorder.state_gaps(),
      recorder.repeats_dropped());
  return 0;
}

const pkm::cell::Component pkm::cell::kLogger{pkm::config::LOGGER, "[--record FILE.mcap]",
                                              run_logger};
