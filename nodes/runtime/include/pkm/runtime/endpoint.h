#pragma once
// Typed writers and readers. Msg is a generated pkm::msg type; message_traits.h maps it to its
// generated type support. write()/take() are real-time friendly for the fixed-size types (no
// allocation by our code after the first sample; see fastdds_backend.cc and cyclone_backend.cc
// for how each backend gets a sample to the node thread).
#include <memory>
#include <string_view>
#include <vector>

#include "pkm/runtime/message_traits.h"
#include "pkm/runtime/participant.h"

namespace pkm::runtime {

namespace detail {
/// How an endpoint wakes the NodeLoop that watches it (runtime/src/loop_signal.h).
struct LoopSignal;

/// The backend's side of one endpoint (runtime/src/backend.h).
class EndpointBackend;

/// One writer or reader, whichever backend the participant has (runtime/src/endpoint.cc).
class EndpointCore {
 public:
  enum class Role { kWriter, kReader };
  /// `history_depth` > 0 overrides the table's history depth (readers only: a recorder keeps a
  /// deep queue; history is not part of QoS matching, so it stays compatible).
  /// `deadline_s` > 0 overrides the table's DEADLINE (readers only: a watchdog may request a
  /// longer period than the writer offers, which still matches).
  EndpointCore(Participant& participant, Role role, std::string_view topic, TopicKind kind,
               std::unique_ptr<TypeSupportHandle> type, int history_depth = 0,
               double deadline_s = 0.0);
  ~EndpointCore();
  EndpointCore(const EndpointCore&) = delete;
  EndpointCore& operator=(const EndpointCore&) = delete;

  bool write(const void* sample) noexcept;
  /// Takes the next unread valid sample into `sample`; false when there is none.
  bool take(void* sample) noexcept;
  /// Appends the status changes since the last call (DDS statuses are read only after DDS
  /// signalled a change; deadline and liveliness of loop topics are checked here, see qos.h).
  void poll_events(std::vector<EndpointEvent>& out);
  const std::string& topic() const { return topic_; }
  int matched() const;

  /// What a sample does to the NodeLoop that watches the endpoint (NodeLoop::Wake).
  enum class DataWake { kNotify, kNone, kInline };
  /// NodeLoop::watch(): data and status changes of this endpoint notify `signal` from now on
  /// (status changes always; data as `data` says).
  void attach(const std::shared_ptr<LoopSignal>& signal, DataWake data = DataWake::kNotify);
  /// A reader with samples that take() would return (may be stale-true, never stale-false
  /// while a sample waits).
  bool readable() const noexcept;

 private:
  std::string topic_;
  std::unique_ptr<EndpointBackend> impl_;
};
}  // namespace detail

template <class Msg>
class Writer {
 public:
  Writer(Participant& p, std::string_view topic, TopicKind kind)
      : core_(p, detail::EndpointCore::Role::kWriter, topic, kind, make_type_support<Msg>()) {}
  /// RT-friendly. False if DDS refused the sample (e.g. no resources).
  bool write(const Msg& sample) noexcept { return core_.write(&sample); }
  detail::EndpointCore& core() { return core_; }

 private:
  detail::EndpointCore core_;
};

template <class Msg>
class Reader {
 public:
  Reader(Participant& p, std::string_view topic, TopicKind kind, int history_depth = 0,
         double deadline_s = 0.0)
      : core_(p, detail::EndpointCore::Role::kReader, topic, kind, make_type_support<Msg>(),
              history_depth, deadline_s) {}
  /// RT-friendly. Takes the next sample; false when none is waiting.
  bool take(Msg& sample) noexcept { return core_.take(&sample); }
  detail::EndpointCore& core() { return core_; }

 private:
  detail::EndpointCore core_;
};

}  // namespace pkm::runtime
