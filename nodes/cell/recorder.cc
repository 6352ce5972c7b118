#include "recorder.h"

#include <algorithm>
#include <chrono>
#include <optional>
#include <stdexcept>

#include <pkm/msg/pkm_msgs.h>

#include "pkm/recording/idl_text.h"
#include "pkm/runtime/cell_topics.h"
#include "pkm/runtime/message_traits.h"
#include "pkm/runtime/qos.h"
#include "redelivery_filter.h"

namespace pkm::cell {
namespace {
constexpr int kRecorderDepth = 10000;

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// The publish time MCAP records: the sender's stamp where the message has one, else 0 (the
// receive time is used).
template <class Msg>
std::int64_t publish_stamp(const Msg& m) {
  if constexpr (requires { m.supervisor_stamp_ns(); })
    return m.supervisor_stamp_ns();  // Command: when the supervisor sent it
  else if constexpr (requires { m.stamp_ns(); })
    return m.stamp_ns();
  else
    return 0;
}

// A transient-local topic's samples may reach a late reader twice (redelivery_filter.h): the
// filter remembers twice the writer's history, the longest stretch a history can overlap the
// live samples over (keep-all: a bound).
std::optional<RedeliveryFilter> redelivery_filter(runtime::TopicKind kind) {
  const auto qos = runtime::qos_for(kind, 1e-3);
  if (qos.durability != runtime::Durability::kTransientLocal) return std::nullopt;
  const int depth = qos.history_depth > 0 ? qos.history_depth : 4096;
  return RedeliveryFilter(2 * static_cast<std::size_t>(depth));
}
}  // namespace

struct Recorder::Channel {
  virtual ~Channel() = default;
  virtual std::size_t take(Recorder& r) = 0;
  virtual int matched() = 0;
  std::string topic;
  std::optional<RedeliveryFilter> repeats;  // transient-local topics only
};

template <class Msg>
struct Recorder::TopicChannel final : Channel {
  TopicChannel(runtime::Participant& p, std::string_view name, runtime::TopicKind kind,
               recording::McapSeries& w)
      : reader(p, name, kind, kRecorderDepth),
        id(w.add_channel(
            w.add_schema(runtime::type_name<Msg>(), "omgidl", recording::message_idl()),
            p.topic_name(name), "cdr")) {
    topic = std::string(name);
    repeats = redelivery_filter(kind);
    // The state in force (newest only): each file of a split recording starts with it.
    if (kind == runtime::TopicKind::kActive || kind == runtime::TopicKind::kResume) w.latch(id);
  }
  std::size_t take(Recorder& r) override {
    std::size_t n = 0;
    std::uint64_t writer = 0;
    while (reader.take(sample, writer)) {
      if constexpr (std::is_same_v<Msg, msg::JointState>)
        r.note_state(static_cast<long long>(sample.seq()));
      if (!runtime::serialize(sample, r.bytes_)) continue;
      if (repeats && !repeats->first_delivery(writer, r.bytes_.data(), r.bytes_.size())) continue;
      const auto now = static_cast<std::uint64_t>(now_ns());
      const auto published = publish_stamp(sample);
      r.writer_.write_message(id, sequence++, now,
                              published > 0 ? static_cast<std::uint64_t>(published) : now,
                              r.bytes_.data(), r.bytes_.size());
      ++n;
    }
    return n;
  }
  int matched() override { return reader.core().matched(); }
  runtime::Reader<Msg> reader;
  std::uint16_t id;
  std::uint32_t sequence = 0;
  Msg sample;
};

Recorder::Recorder(runtime::Participant& participant, runtime::NodeLoop& loop,
                   recording::McapSeries& writer)
    : writer_(writer) {
  runtime::for_each_cell_topic([&](auto type, std::string_view name, runtime::TopicKind kind) {
    using Msg = typename decltype(type)::type;
    auto channel = std::make_unique<TopicChannel<Msg>>(participant, name, kind, writer);
    loop.watch(channel->reader.core(), runtime::NodeLoop::Wake::kOnTimeout);
    channels_.push_back(std::move(channel));
  });
}

Recorder::~Recorder() = default;

std::size_t Recorder::take_all() {
  std::size_t n = 0;
  for (auto& c : channels_) n += c->take(*this);
  return n;
}

int Recorder::matched(std::string_view topic) const {
  for (const auto& c : channels_)
    if (c->topic == topic) return c->matched();
  throw std::logic_error("Recorder: no topic '" + std::string(topic) + "' in the cell's table");
}

long long Recorder::repeats_dropped() const {
  long long n = 0;
  for (const auto& c : channels_) n += c->repeats ? c->repeats->repeats() : 0;
  return n;
}

void Recorder::note_state(long long seq) {
  if (seq > last_state_ + 1 && last_state_ >= 0) state_gaps_ += seq - last_state_ - 1;
  last_state_ = std::max(last_state_, seq);
}

}  // namespace pkm::cell
