#pragma once
// The seam between the runtime's vendor-free interface and a DDS implementation (Fast DDS 2.9 in
// fastdds_backend.cc, Cyclone DDS 0.10 in cyclone_backend.cc). Private to nodes/runtime: a backend
// makes endpoints; everything both share (the wake-up of the node loop, the runtime's own
// DEADLINE/liveliness monitor, turning status totals into events) lives here once.
#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "loop_signal.h"
#include "pkm/runtime/discovery.h"
#include "pkm/runtime/endpoint.h"
#include "pkm/runtime/participant.h"

namespace pkm::runtime::detail {

/// What an endpoint is, as the backend gets it from EndpointCore.
struct EndpointRequest {
  EndpointCore::Role role = EndpointCore::Role::kReader;
  std::string topic;  ///< the full DDS topic name
  std::string who;    ///< "node N, topic T: ", the start of every error message
  TopicKind kind = TopicKind::kState;
  TopicQos qos;  ///< the table's, with the reader's overrides applied
  std::unique_ptr<TypeSupportHandle> type;
};

/// True when deadline and liveliness of the loop topics are DDS policies (PKM_DDS_TIMERS=1)
/// instead of the runtime's Monitor below (both backends: a DDS timer per sample is extra
/// thread wake-ups per hop).
bool dds_timers();
std::int64_t mono_ns() noexcept;

// A lock held for a few hundred nanoseconds by a DDS thread and the node thread: spin briefly
// before sleeping, so a short overlap never costs a context switch.
class QuickLock {
 public:
  explicit QuickLock(std::mutex& m) : m_(m) {
    for (int i = 0; i < 100; ++i) {
      if (m_.try_lock()) return;
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
    }
    m_.lock();
  }
  ~QuickLock() {
    m_.unlock();
  }
  QuickLock(const QuickLock&) = delete;
  QuickLock& operator=(const QuickLock&) = delete;

 private:
  std::mutex& m_;
};

inline constexpr int kInstances = 16;  // keyed topics: controllers, nodes

// Sample times per instance (deadline) and per writer (liveliness), checked lazily: no timer.
// Handle: the vendor's instance/writer handle (equality comparable, value-initialisable).
template <class Handle>
struct Monitor {
  std::int64_t deadline_ns = 0;  // 0: not monitored
  std::int64_t lease_ns = 0;     // 0: not monitored (readers only)
  struct Instance {
    Handle handle{};
    std::int64_t last_ns = 0;  // 0: slot unused
    std::int64_t counted = 0;  // misses already counted since last_ns
  };
  struct Source {
    Handle writer{};
    std::int64_t last_ns = 0;
  };
  std::array<Instance, kInstances> instances{};
  std::array<Source, kInstances> sources{};
  int deadline_total = 0;

  bool active() const { return deadline_ns > 0 || lease_ns > 0; }

  // Under the endpoint's lock.
  void note(const Handle& instance, const Handle& writer, std::int64_t now) {
    if (deadline_ns > 0) {
      Instance* slot = nullptr;
      for (auto& i : instances)
        if (i.last_ns != 0 && i.handle == instance) {
          slot = &i;
          break;
        }
      if (!slot)
        slot = &*std::min_element(instances.begin(), instances.end(),
                                  [](const Instance& a, const Instance& b) {
                                    return a.last_ns < b.last_ns;  // free (0) or oldest
                                  });
      slot->handle = instance;
      slot->last_ns = now;
      slot->counted = 0;
    }
    if (lease_ns > 0) {
      Source* src = nullptr;
      for (auto& w : sources)
        if (w.last_ns != 0 && w.writer == writer) {
          src = &w;
          break;
        }
      if (!src)
        src = &*std::min_element(
            sources.begin(), sources.end(),
            [](const Source& a, const Source& b) { return a.last_ns < b.last_ns; });
      src->writer = writer;
      src->last_ns = now;
    }
  }

  // Under the endpoint's lock: DDS semantics, one miss per full period without a sample, per
  // instance, from its first sample on.
  int deadline_misses(std::int64_t now) {
    for (auto& i : instances) {
      if (i.last_ns == 0) continue;
      const std::int64_t misses = (now - i.last_ns) / deadline_ns;
      if (misses > i.counted) {
        deadline_total += static_cast<int>(misses - i.counted);
        i.counted = misses;
      }
    }
    return deadline_total;
  }

  void liveliness(std::int64_t now, int& alive, int& not_alive) const {
    alive = not_alive = 0;
    for (const auto& w : sources) {
      if (w.last_ns == 0) continue;
      if (now - w.last_ns <= lease_ns)
        ++alive;
      else
        ++not_alive;
    }
  }
};

/// One endpoint of a backend. The base holds what every backend does the same way: waking the
/// NodeLoop that watches it, and turning status totals into EndpointEvents (only changes).
class EndpointBackend {
 public:
  explicit EndpointBackend(std::string topic) : topic_(std::move(topic)) {}
  virtual ~EndpointBackend() = default;
  EndpointBackend(const EndpointBackend&) = delete;
  EndpointBackend& operator=(const EndpointBackend&) = delete;

  virtual bool write(const void* sample) noexcept = 0;
  /// (Reliable writers) waits until every matched reader acknowledged what was written, or
  /// `timeout`; true if they did.
  virtual bool wait_for_acks(std::chrono::nanoseconds timeout) = 0;
  /// `writer` (may be null): the sample's writer as a 64-bit id, stable while it is matched
  /// (the vendor's publication handle), never 0.
  virtual bool take(void* sample, std::uint64_t* writer) noexcept = 0;
  /// `now_ns`: mono_ns() as the caller read it once for all its endpoints (a node polls a dozen
  /// every cycle; a clock read each was ~1 µs a cycle on this VM at 10 kHz).
  virtual void poll_events(std::vector<EndpointEvent>& out, std::int64_t now_ns) = 0;
  /// A reader with samples that take() would return (may be stale-true, never stale-false).
  virtual bool readable() const noexcept = 0;

  int matched() const { return matched_; }
  /// The matched endpoints in this process served by the runtime's intra-process delivery.
  virtual int local_matched() const noexcept { return 0; }
  /// (Readers) a writer that was matched and is not any more (it left, or its lease ran out):
  /// its id, as take() named its samples; false when none left since the last call. Lock-free
  /// while no writer left (a node asks every cycle).
  bool take_gone_writer(std::uint64_t& writer) noexcept {
    if (!any_gone_.load(std::memory_order_acquire)) return false;
    std::lock_guard<std::mutex> l(writers_lock_);
    if (gone_.empty()) return false;
    writer = gone_.front();
    gone_.erase(gone_.begin());
    any_gone_.store(!gone_.empty(), std::memory_order_release);
    return true;
  }
  /// (Readers) RT, lock-free: the first 48 bits of a matched writer's GUID prefix, its
  /// participant key — under DDS Security, bit 1 and 47 bits of SHA-256 of the participant's
  /// certificate subject (DDS Security 1.1 §9.3.3) —, 0 if unknown.
  std::uint64_t participant_key(std::uint64_t writer) const noexcept {
    for (const auto& k : keys_)
      if (k.writer.load(std::memory_order_acquire) == writer && writer != 0)
        return k.key.load(std::memory_order_relaxed);
    return 0;
  }
  /// (Readers; not for the loop) the GUID of a matched writer, 32 hex digits (its first 24:
  /// the participant's GUID prefix); "" if unknown.
  virtual std::string writer_guid(std::uint64_t writer) const {
    std::lock_guard<std::mutex> l(writers_lock_);
    const auto it = guids_.find(writer);
    return it == guids_.end() ? std::string() : it->second;
  }
  void attach(const std::shared_ptr<LoopSignal>& signal, Wake wake) {
    if (wake == Wake::kInline && !runs_inline()) wake = Wake::kOnData;
    wake_.store(wake);
    signals_.push_back(signal);
    signal_.store(signal.get(), std::memory_order_release);
    signal->notify();  // anything that arrived before the loop watched us
  }

 protected:
  /// Whether this backend may run the node's cycle in its listener (NodeLoop::Wake::kInline).
  virtual bool runs_inline() const noexcept { return false; }
  void notify() noexcept {
    if (LoopSignal* s = signal_.load(std::memory_order_acquire)) s->notify();
  }
  /// In the listener, once the sample can be taken.
  void notify_data() noexcept {
    switch (wake_.load(std::memory_order_relaxed)) {
      case Wake::kOnData:
        notify();
        break;
      case Wake::kInline:
        if (LoopSignal* s = signal_.load(std::memory_order_acquire)) s->deliver();
        break;
      case Wake::kOnTimeout:
        break;
    }
  }

  // --- events: report a status total when it changed since the last report -----------------
  using Kind = EndpointEvent::Kind;
  void report(std::vector<EndpointEvent>& out, Kind kind, int total, int& last,
              std::string detail = {}) {
    if (total != last) out.push_back({kind, topic_, total, total - last, std::move(detail)});
    last = total;
  }
  void report_matched(std::vector<EndpointEvent>& out, int current) {
    if (current != matched_)
      out.push_back({current > matched_ ? Kind::kMatched : Kind::kUnmatched,
                     topic_,
                     current,
                     current - matched_,
                     {}});
    matched_ = current;
  }
  void report_alive(std::vector<EndpointEvent>& out, int alive, int not_alive) {
    if (alive != alive_ || not_alive != not_alive_)
      out.push_back({Kind::kLivelinessChanged, topic_, alive, alive - alive_,
                     std::to_string(not_alive) + " not alive"});
    alive_ = alive;
    not_alive_ = not_alive;
  }
  /// The runtime's deadline and liveliness (no DDS timers), from the sample times. `lock`
  /// guards the monitor where a DDS thread notes samples too (Fast DDS's pre-take); nullptr
  /// where only the thread using the endpoint touches it (Cyclone).
  template <class Handle>
  void report_monitor(std::vector<EndpointEvent>& out, Monitor<Handle>& monitor, std::mutex* lock,
                      std::int64_t now) {
    if (!monitor.active()) return;
    int misses = 0, alive = 0, not_alive = 0;
    {
      std::optional<QuickLock> l;
      if (lock) l.emplace(*lock);
      if (monitor.deadline_ns > 0) misses = monitor.deadline_misses(now);
      if (monitor.lease_ns > 0) monitor.liveliness(now, alive, not_alive);
    }
    if (monitor.deadline_ns > 0) report(out, Kind::kDeadlineMissed, misses, deadline_);
    if (monitor.lease_ns > 0) report_alive(out, alive, not_alive);
  }
  /// Sets up `monitor` from the endpoint's QoS (unless DDS timers do it).
  template <class Handle>
  static void configure(Monitor<Handle>& monitor, const EndpointRequest& r) {
    if (dds_timers()) return;
    monitor.deadline_ns = static_cast<std::int64_t>(r.qos.deadline_s * 1e9);
    if (r.role == EndpointCore::Role::kReader)
      monitor.lease_ns = static_cast<std::int64_t>(r.qos.liveliness_lease_s * 1e9);
  }

  /// In a listener (DDS thread): a writer matched (`guid`: "" when the backend looks it up on
  /// demand) or gone.
  void note_writer_matched(std::uint64_t writer, std::string guid) {
    if (guid.empty()) return;
    std::lock_guard<std::mutex> l(writers_lock_);
    guids_[writer] = std::move(guid);
  }
  /// In a listener (DDS thread): a matched writer's GUID (16 bytes): its participant key, kept.
  void note_participant_key(std::uint64_t writer, const unsigned char* guid) {
    std::uint64_t key = 0;
    for (int i = 0; i < 6; ++i) key = (key << 8) | guid[i];
    std::lock_guard<std::mutex> l(writers_lock_);  // one writer of the table at a time
    KeySlot* free = nullptr;
    for (auto& k : keys_) {
      const std::uint64_t w = k.writer.load(std::memory_order_relaxed);
      if (w == writer) return;
      if (w == 0 && !free) free = &k;
    }
    if (!free) free = &keys_[next_key_slot_++ % keys_.size()];  // more writers than slots
    free->writer.store(0, std::memory_order_release);
    free->key.store(key, std::memory_order_relaxed);
    free->writer.store(writer, std::memory_order_release);
  }
  void note_writer_gone(std::uint64_t writer) {
    for (auto& k : keys_)
      if (k.writer.load(std::memory_order_relaxed) == writer) k.writer.store(0);
    {
      std::lock_guard<std::mutex> l(writers_lock_);
      gone_.push_back(writer);
      guids_.erase(writer);
      any_gone_.store(true, std::memory_order_release);
    }
    notify();
  }

  const std::string topic_;
  // Last totals reported.
  int deadline_ = 0, liveliness_ = 0, incompatible_ = 0, lost_ = 0;

 private:
  int matched_ = 0;
  int alive_ = 0, not_alive_ = 0;
  std::atomic<LoopSignal*> signal_{nullptr};
  std::vector<std::shared_ptr<LoopSignal>> signals_;  // keeps every attached signal alive
  std::atomic<Wake> wake_{Wake::kOnData};
  mutable std::mutex writers_lock_;  // gone_ and guids_, shared with the DDS threads
  std::vector<std::uint64_t> gone_;
  std::map<std::uint64_t, std::string> guids_;
  std::atomic<bool> any_gone_{false};
  struct KeySlot {
    std::atomic<std::uint64_t> writer{0}, key{0};
  };
  std::array<KeySlot, 32> keys_{};  // participant keys of the matched writers
  std::size_t next_key_slot_ = 0;
};

}  // namespace pkm::runtime::detail

namespace pkm::runtime {

/// A backend's participant: makes the endpoints (throws RuntimeError with `request.who`).
struct Participant::Impl {
  virtual ~Impl() = default;
  virtual std::unique_ptr<detail::EndpointBackend> make_endpoint(detail::EndpointRequest r) = 0;

  // Remote participants DDS Security refused: noted by the backend's DDS threads. The flag keeps
  // take_refused() lock-free when there is nothing (a node polls every cycle).
  void note_refused(RefusedParticipant r) {
    std::lock_guard<std::mutex> l(refused_lock);
    refused.push_back(std::move(r));
    any_refused.store(true, std::memory_order_release);
  }
  std::atomic<bool> any_refused{false};
  std::mutex refused_lock;
  std::vector<RefusedParticipant> refused;
};

namespace detail {
/// config.profile_file and config.backend are resolved (no defaults left to apply).
std::unique_ptr<Participant::Impl> make_fastdds_participant(const ParticipantConfig& config);
std::unique_ptr<Participant::Impl> make_cyclone_participant(const ParticipantConfig& config);

/// What a backend's discovery has learnt (filled from its DDS threads or its poll()).
struct DiscoveryImpl {
  virtual ~DiscoveryImpl() = default;
  virtual void poll() {}  ///< takes what discovery delivered since (backends that pull)
  std::mutex m;
  std::string own_guid;                                        ///< this tool's participant
  std::map<std::string, DiscoveredParticipant> participants;   ///< by GUID prefix (hex)
  std::map<std::string, DiscoveredEndpoint> writers, readers;  ///< by endpoint GUID (hex)
};
std::unique_ptr<DiscoveryImpl> make_fastdds_discovery(const ParticipantConfig& config);
std::unique_ptr<DiscoveryImpl> make_cyclone_discovery(const ParticipantConfig& config);
/// Hex of `n` bytes (GUIDs).
std::string hex(const unsigned char* v, int n);
/// Resolves the backend and its configuration file as Participant does (who: for errors).
void resolve_participant_config(ParticipantConfig& config);
}  // namespace detail

}  // namespace pkm::runtime
