#pragma once
// Typed writers and readers. Msg is a generated pkm::msg type; message_traits.h maps it to its
// generated type support. write()/take() are real-time friendly for the fixed-size types (no
// allocation by our code after the first sample; see fastdds_backend.cc and cyclone_backend.cc
// for how each backend gets a sample to the node thread).
#include <chrono>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "pkm/runtime/message_traits.h"
#include "pkm/runtime/participant.h"

namespace pkm::runtime {

/// How an endpoint's data wakes the NodeLoop that watches it (NodeLoop::Wake).
enum class Wake {
  kOnData,     ///< every sample wakes wait() (the default)
  kOnTimeout,  ///< samples never wake wait(); they are seen at the next wake-up for another
               ///< reason or when wait()'s timeout ends — for a recorder that takes in batches
               ///< (each wake-up of a process costs context switches on a shared host).
               ///< Status changes still wake the loop.
  kInline,     ///< during run(): a sample runs the cycle at once in the DDS thread that
               ///< delivered it (no wake-up of the node thread: the loop topics' hop cost on
               ///< a small host). Backends that cannot (Fast DDS: its listener holds the
               ///< reader's lock, and answering there was not faster) treat it as kOnData.
};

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
  /// (Reliable writers; not for the loop) blocks until every matched reader acknowledged what
  /// was written, or `timeout` passed; true if they did.
  bool wait_for_acks(std::chrono::nanoseconds timeout);
  /// Takes the next unread valid sample into `sample`; false when there is none. `writer` (may
  /// be null): which writer sent it, a 64-bit id that is stable while that writer is matched and
  /// differs between writers (the vendor's publication handle), never 0.
  bool take(void* sample, std::uint64_t* writer = nullptr) noexcept;
  /// Appends the status changes since the last call (DDS statuses are read only after DDS
  /// signalled a change; deadline and liveliness of loop topics are checked here, see qos.h).
  void poll_events(std::vector<EndpointEvent>& out);
  /// The same at `now_ns` (the monotonic clock in ns, read once by a caller polling many).
  void poll_events(std::vector<EndpointEvent>& out, std::int64_t now_ns);
  const std::string& topic() const { return topic_; }
  /// Matched endpoints (as of the last poll_events), those in this process included.
  int matched() const;
  /// Of those, the endpoints in this process that the runtime's intra-process delivery serves
  /// (Cyclone's loop topics: runtime/src/local_delivery.h); 0 where the vendor delivers.
  int local_matched() const;
  /// (Readers) a writer that was matched and no longer is (it left, or its lease expired), as
  /// take() named it; false when none left since the last call. RT-friendly while none left.
  bool take_gone_writer(std::uint64_t& writer) noexcept;
  /// (Readers) RT, lock-free: the first 48 bits of a matched writer's GUID prefix (0: not
  /// known yet). Under DDS Security both vendors derive them from the participant's identity
  /// certificate — bit 1, then SHA-256 of its subject name (DDS Security 1.1 §9.3.3; measured,
  /// deploy/dds/README.md) —, so they say which identity wrote a sample.
  std::uint64_t participant_key(std::uint64_t writer) const noexcept;
  /// (Readers; not for the loop) a matched writer's GUID, 32 hex digits, the first 24 its
  /// participant's GUID prefix (as Discovery names participants); "" if unknown.
  std::string writer_guid(std::uint64_t writer) const;

  /// NodeLoop::watch(): data and status changes of this endpoint notify `signal` from now on
  /// (status changes always; data as `wake` says).
  void attach(const std::shared_ptr<LoopSignal>& signal, Wake wake = Wake::kOnData);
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
  /// RT-friendly. The same, and which writer sent it (EndpointCore::take).
  bool take(Msg& sample, std::uint64_t& writer) noexcept { return core_.take(&sample, &writer); }
  detail::EndpointCore& core() { return core_; }

 private:
  detail::EndpointCore core_;
};

}  // namespace pkm::runtime
