// logger: records every loop topic to an MCAP file — message encoding "cdr" (the bytes DDS
// carries), the IDL text as "omgidl" schema — flushed every 50 ms so that a killed logger leaves
// a file whose complete records all decode. Counts sequence gaps of the state stream.
#include <cstdio>

#include <pkm/msg/pkm_msgs.h>

#include "cell_node.h"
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

int main(int argc, char** argv) {
  runtime::NodeLoop loop;
  loop.handle_shutdown_signals();
  const auto o = cell::parse_options(argc, argv, "logger", "--record FILE.mcap");
  auto log = cell::make_logger(o.node);
  if (o.record.empty()) {
    std::fprintf(stderr, "logger: --record FILE.mcap is required\n");
    return 2;
  }
  const auto scenario = scenarios::Scenario::load(o.scenario);
  const int samples = cell::sample_count(scenario);
  const double dt = 1.0 / scenario.rate_hz();
  runtime::Participant participant(
      {o.node, "", "pkm_loopback", o.domain, o.prefix, cell::qos_period(o, dt)});
  recording::McapWriter writer(o.record, "pkm-cell", "pkm-cell logger");
  auto schema = [&](const std::string& name) {
    return writer.add_schema(name, "omgidl", recording::message_idl());
  };
  Channel<msg::JointState> state(participant, "state", runtime::TopicKind::kState, writer,
                                 schema(runtime::type_name<msg::JointState>()));
  Channel<msg::Setpoint> setpoint(participant, "setpoint", runtime::TopicKind::kSetpoint, writer,
                                  schema(runtime::type_name<msg::Setpoint>()));
  Channel<msg::Effort> effort(participant, "effort", runtime::TopicKind::kEffort, writer,
                              schema(runtime::type_name<msg::Effort>()));
  Channel<msg::Command> command(participant, "command", runtime::TopicKind::kCommand, writer,
                                schema(runtime::type_name<msg::Command>()));
  writer.flush();
  loop.watch(state.reader);
  loop.watch(setpoint.reader);
  loop.watch(effort.reader);
  loop.watch(command.reader);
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
  msg::Setpoint sp;
  msg::Effort ef;
  msg::Command cm;
  auto last_flush = std::chrono::steady_clock::now();
  log->info("cycle 0: recording to {}", o.record);
  while (!loop.stopped() && last_state < samples) {
    loop.wait(20ms);
    while (state.reader.take(st)) {
      const auto seq = static_cast<long long>(st.seq());
      if (seq > last_state + 1 && last_state >= 0) gaps += seq - last_state - 1;
      last_state = std::max(last_state, seq);
      if (runtime::serialize(st, bytes))
        writer.write_message(state.id, state.sequence++, static_cast<std::uint64_t>(cell::now_ns()),
                             static_cast<std::uint64_t>(st.stamp_ns()), bytes.data(), bytes.size());
    }
    record(setpoint, sp, [](const msg::Setpoint&) { return std::int64_t{0}; });
    record(effort, ef, [](const msg::Effort& e) { return e.stamp_ns(); });
    record(command, cm, [](const msg::Command& c) { return c.supervisor_stamp_ns(); });
    (void)loop.drain_events();
    if (std::chrono::steady_clock::now() - last_flush > 50ms) {
      writer.flush();
      last_flush = std::chrono::steady_clock::now();
    }
  }
  writer.finish();
  std::printf("{\"messages\": %llu, \"state_gaps\": %lld}\n",
              static_cast<unsigned long long>(writer.messages()), gaps);
  log->info("cycle {}: done, {} messages, {} state gaps", last_state, writer.messages(), gaps);
  return 0;
}
