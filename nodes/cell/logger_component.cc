// logger: records every topic of the cell (loop, status, events, rejections, requests, replies) to
// an MCAP file — message encoding "cdr" (the bytes DDS carries), the IDL text as "omgidl" schema —
// flushed every 50 ms so that a killed logger leaves a file whose complete records all decode.
// Counts sequence gaps of the state stream.
#include <cstdio>

#include <pkm/msg/pkm_msgs.h>

#include "cell_components.h"
#include "pkm/recording/idl_text.h"
#include "pkm/recording/mcap.h"

using namespace pkm;
using namespace std::chrono_literals;

namespace {
constexpr int kRecorderDepth = 10000;  // a recorder queues deep: it must not drop samples

template <class Msg>
struct Channel {
  runtime::Reader<Msg> reader;
  std::uint16_t id;
  std::uint32_t sequence = 0;
  Channel(runtime::Participant& p, const char* topic, runtime::TopicKind kind,
          recording::McapWriter& w, std::uint16_t schema)
      : reader(p, topic, kind, kRecorderDepth),
        id(w.add_channel(schema, p.topic_name(topic), "cdr")) {}
};
}  // namespace

static int run_logger(cell::Node& node) {
  auto& log = node.log();
  auto& loop = node.loop();
  const int samples = node.samples();
  auto& participant = node.participant();
  std::string path = node.options().record;
  if (path.empty()) path = node.graph().spec().logger().path();
  if (path.empty()) path = "run.mcap";
  recording::McapWriter writer(path, "pkm-cell", "pkm-cell logger");
  auto schema = [&](const std::string& name) {
    return writer.add_schema(name, "omgidl", recording::message_idl());
  };
  Channel<msg::JointState> state(participant, "state", runtime::TopicKind::kState, writer,
                                 schema(runtime::type_name<msg::JointState>()));
  Channel<msg::SetpointBatch> setpoint(participant, "setpoint", runtime::TopicKind::kSetpoint,
                                       writer, schema(runtime::type_name<msg::SetpointBatch>()));
  Channel<msg::Effort> effort(participant, "effort", runtime::TopicKind::kEffort, writer,
                              schema(runtime::type_name<msg::Effort>()));
  Channel<msg::Command> command(participant, "command", runtime::TopicKind::kCommand, writer,
                                schema(runtime::type_name<msg::Command>()));
  // The operator's and the nodes' side of the run: every trip, stop and request is on record.
  Channel<msg::NodeStatus> status(participant, "status", runtime::TopicKind::kStatus, writer,
                                  schema(runtime::type_name<msg::NodeStatus>()));
  Channel<msg::Event> events(participant, "events", runtime::TopicKind::kEvent, writer,
                             schema(runtime::type_name<msg::Event>()));
  Channel<msg::Rejection> rejections(participant, "rejections", runtime::TopicKind::kRejection,
                                     writer, schema(runtime::type_name<msg::Rejection>()));
  Channel<msg::RunResult> results(participant, "result", runtime::TopicKind::kResult, writer,
                                  schema(runtime::type_name<msg::RunResult>()));
  Channel<msg::Resume> resumes(participant, "resume", runtime::TopicKind::kResume, writer,
                               schema(runtime::type_name<msg::Resume>()));
  Channel<msg::ActiveController> actives(participant, "active", runtime::TopicKind::kActive, writer,
                                         schema(runtime::type_name<msg::ActiveController>()));
  Channel<msg::Request> requests(participant, "request", runtime::TopicKind::kRequest, writer,
                                 schema(runtime::type_name<msg::Request>()));
  Channel<msg::Reply> replies(participant, "reply", runtime::TopicKind::kReply, writer,
                              schema(runtime::type_name<msg::Reply>()));
  writer.flush();
  // A recorder takes in batches: its samples never wake it (it wakes every 20 ms), so it does
  // not add a context switch per sample to a loop sharing its CPUs; its queues are deep.
  using Wake = runtime::NodeLoop::Wake;
  for (auto* core : {&status.reader.core(), &events.reader.core(), &rejections.reader.core(),
                     &results.reader.core(), &resumes.reader.core(), &actives.reader.core(),
                     &requests.reader.core(), &replies.reader.core(), &state.reader.core(),
                     &setpoint.reader.core(), &effort.reader.core(), &command.reader.core()})
    loop.watch(*core, Wake::kOnTimeout);
  std::vector<std::uint8_t> bytes;
  long long last_state = -1, gaps = 0;
  // publish time: the sender's stamp where the message has one, else the receive time.
  auto record = [&](auto& channel, auto& sample, auto publish_ns) {
    while (channel.reader.take(sample)) {
      if (!runtime::serialize(sample, bytes)) continue;
      const auto now = static_cast<std::uint64_t>(cell::now_ns());
      const auto published = publish_ns(sample);
      writer.write_message(channel.id, channel.sequence++, now,
                           published > 0 ? static_cast<std::uint64_t>(published) : now,
                           bytes.data(), bytes.size());
    }
  };
  msg::JointState st;
  msg::SetpointBatch sp;
  msg::Effort ef;
  msg::Command cm;
  msg::NodeStatus ns;
  msg::Event ev;
  msg::Rejection rj;
  msg::RunResult rs;
  msg::Resume ru;
  msg::ActiveController ac;
  msg::Request rq;
  msg::Reply rp;
  auto take_states = [&] {
    while (state.reader.take(st)) {
      const auto seq = static_cast<long long>(st.seq());
      if (seq > last_state + 1 && last_state >= 0) gaps += seq - last_state - 1;
      last_state = std::max(last_state, seq);
      if (runtime::serialize(st, bytes))
        writer.write_message(state.id, state.sequence++, static_cast<std::uint64_t>(cell::now_ns()),
                             static_cast<std::uint64_t>(st.stamp_ns()), bytes.data(), bytes.size());
    }
  };
  auto last_flush = std::chrono::steady_clock::now();
  log.info("cycle 0: recording to {}", path);
  // Recording once every writer of the loop is matched on this side too (the plant waits for
  // it): a writer of another vendor may match our reader before our reader knows it, and its
  // best-effort states until then are lost — measured once: the first 885 of 2 401 states.
  const auto& graph = node.graph();
  const auto count = [&](config::NodeKind kind) {
    return static_cast<int>(graph.nodes_of(kind).size());
  };
  const int plants = count(config::PLANT_SERVER), supervisors = count(config::SUPERVISOR),
            controllers = count(config::CONTROLLER), trajectories = count(config::TRAJECTORY);
  auto matched_all = [&] {
    return state.reader.core().matched() >= plants &&
           command.reader.core().matched() >= supervisors &&
           effort.reader.core().matched() >= controllers &&
           setpoint.reader.core().matched() >= trajectories;
  };
  bool recording = false;
  node.set_state(msg::NODE_STARTING, "matching the loop's writers");
  while (!loop.stopped() && last_state < samples) {
    if (!recording && matched_all()) {
      recording = true;
      node.set_state(msg::NODE_RUNNING, path);
      log.info("cycle {}: every writer of the loop matched: recording", last_state + 1);
    }
    loop.wait(20ms);
    take_states();
    record(setpoint, sp, [](const msg::SetpointBatch&) { return std::int64_t{0}; });
    record(effort, ef, [](const msg::Effort& e) { return e.stamp_ns(); });
    record(command, cm, [](const msg::Command& c) { return c.supervisor_stamp_ns(); });
    record(status, ns, [](const msg::NodeStatus& x) { return x.stamp_ns(); });
    record(events, ev, [](const msg::Event& x) { return x.stamp_ns(); });
    record(rejections, rj, [](const msg::Rejection& x) { return x.stamp_ns(); });
    record(resumes, ru, [](const msg::Resume&) { return std::int64_t{0}; });
    record(actives, ac, [](const msg::ActiveController&) { return std::int64_t{0}; });
    record(requests, rq, [](const msg::Request&) { return std::int64_t{0}; });
    record(replies, rp, [](const msg::Reply& x) { return x.stamp_ns(); });
    node.set_cycle(static_cast<std::uint64_t>(last_state + 1), last_state);
    (void)node.poll();
    if (std::chrono::steady_clock::now() - last_flush > 50ms) {
      writer.flush();
      last_flush = std::chrono::steady_clock::now();
    }
  }
  node.set_state(msg::NODE_STOPPED, std::to_string(writer.messages()) + " messages");
  // The nodes' final status and events arrive after the last state: take them too.
  const auto until = std::chrono::steady_clock::now() + 300ms;
  while (std::chrono::steady_clock::now() < until && !loop.stopped()) {
    loop.wait(20ms);
    take_states();
    record(status, ns, [](const msg::NodeStatus& x) { return x.stamp_ns(); });
    record(events, ev, [](const msg::Event& x) { return x.stamp_ns(); });
    record(rejections, rj, [](const msg::Rejection& x) { return x.stamp_ns(); });
    record(results, rs, [](const msg::RunResult& x) { return x.stamp_ns(); });
    record(command, cm, [](const msg::Command& c) { return c.supervisor_stamp_ns(); });
    record(effort, ef, [](const msg::Effort& e) { return e.stamp_ns(); });
    record(replies, rp, [](const msg::Reply& x) { return x.stamp_ns(); });
    record(actives, ac, [](const msg::ActiveController&) { return std::int64_t{0}; });
    (void)node.poll();
  }
  writer.finish();
  std::printf("{\"messages\": %llu, \"state_gaps\": %lld}\n",
              static_cast<unsigned long long>(writer.messages()), gaps);
  log.info("cycle {}: done, {} messages, {} state gaps", last_state, writer.messages(), gaps);
  return 0;
}

const pkm::cell::Component pkm::cell::kLogger{pkm::config::LOGGER, "logger", "[--record FILE.mcap]",
                                              run_logger};
