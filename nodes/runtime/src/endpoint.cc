#include "pkm/runtime/endpoint.h"

#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/status/StatusMask.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <thread>

#include "loop_signal.h"
#include "participant_impl.h"

// How a sample reaches the node thread (the hop latency, see bench/README.md "latency"):
//  - Every endpoint has a DDS listener (no WaitSet, no StatusCondition): data and status changes
//    notify the LoopSignal of the NodeLoop that watches it, a futex word.
//  - Keep-last-1 readers (state, effort, command, status …) are taken inside on_data_available,
//    on the DDS receive thread that already holds the reader's lock, into a small buffer with the
//    same keep-last-1-per-instance semantics; take() in the node thread moves the sample out of
//    that buffer, so the node thread never blocks on a DDS lock right after its wake-up. Deeper
//    readers (setpoints, recorders) are taken from DDS by take() as before.
//  - DDS statuses are read (get_*_status, each a DDS lock) only after DDS called the listener.
//  - DEADLINE and liveliness of the loop topics are checked by the runtime from sample times in
//    poll_events(), not by DDS timers: Fast DDS 2.9 re-arms a timer of its event thread on every
//    sample for each (writer and reader, deadline and liveliness), i.e. extra thread wake-ups per
//    hop. PKM_DDS_TIMERS=1 restores the DDS policies (for comparisons, or interop with a foreign
//    reader that requests a DEADLINE).

namespace pkm::runtime::detail {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;
using eprosima::fastrtps::rtps::InstanceHandle_t;

namespace {

bool dds_timers() {
  static const bool on = [] {
    const char* e = std::getenv("PKM_DDS_TIMERS");
    return e && std::strcmp(e, "1") == 0;
  }();
  return on;
}

std::int64_t mono_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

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

constexpr int kInstances = 16;  // keyed topics: controllers, nodes

// Keep-last-1 loop topics that are reliable: the newest sample is all that matters, so no
// heartbeat rides on every sample (each one made the reader answer with an ACKNACK: two more
// wake-ups per hop); a periodic heartbeat still repairs a lost newest sample.
bool lean_reliable(const TopicQos& t) {
  return t.reliability == Reliability::kReliable && t.durability == Durability::kVolatile &&
         t.history_depth == 1;
}

template <class Qos>
void apply(const TopicQos& t, Qos& q) {
  q.reliability().kind = t.reliability == Reliability::kReliable ? RELIABLE_RELIABILITY_QOS
                                                                 : BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind = t.durability == Durability::kTransientLocal ? TRANSIENT_LOCAL_DURABILITY_QOS
                                                                    : VOLATILE_DURABILITY_QOS;
  // Fast DDS's default resource limits cap an instance at 400 samples, which silently stalls a
  // deep history: size them to the history.
  const int samples = t.history_depth > 0 ? std::max(t.history_depth, 1) : 5000;
  if (t.history_depth > 0) {
    q.history().kind = KEEP_LAST_HISTORY_QOS;
    q.history().depth = t.history_depth;
  } else {
    q.history().kind = KEEP_ALL_HISTORY_QOS;
  }
  // Zero-copy data sharing (on by default for plain types on one host) is off: a late-joining
  // transient-local reader of the setpoint stream sometimes got nothing with it (Fast DDS 2.9),
  // and it did not shorten the hop in latency_probe either.
  q.data_sharing().off();
  q.resource_limits().max_instances = kInstances;
  q.resource_limits().max_samples = samples * kInstances;
  q.resource_limits().max_samples_per_instance = samples;
  q.resource_limits().allocated_samples = std::min(samples, 100);
  if (dds_timers()) {
    if (t.deadline_s > 0) q.deadline().period = Duration_t(t.deadline_s);
    if (t.liveliness_lease_s > 0) {
      q.liveliness().kind = AUTOMATIC_LIVELINESS_QOS;
      q.liveliness().lease_duration = Duration_t(t.liveliness_lease_s);
      q.liveliness().announcement_period = Duration_t(t.liveliness_lease_s / 3.0);
    }
  }
}

std::string policy_name(QosPolicyId_t id) {
  switch (id) {
    case RELIABILITY_QOS_POLICY_ID:
      return "RELIABILITY";
    case DURABILITY_QOS_POLICY_ID:
      return "DURABILITY";
    case DEADLINE_QOS_POLICY_ID:
      return "DEADLINE";
    case LIVELINESS_QOS_POLICY_ID:
      return "LIVELINESS";
    case HISTORY_QOS_POLICY_ID:
      return "HISTORY";
    case OWNERSHIP_QOS_POLICY_ID:
      return "OWNERSHIP";
    default:
      return "policy " + std::to_string(static_cast<int>(id));
  }
}

// Sample times per instance (deadline) and per writer (liveliness), checked lazily: no timer.
struct Monitor {
  std::int64_t deadline_ns = 0;  // 0: not monitored
  std::int64_t lease_ns = 0;     // 0: not monitored (readers only)
  struct Instance {
    InstanceHandle_t handle;
    std::int64_t last_ns = 0;  // 0: slot unused
    std::int64_t counted = 0;  // misses already counted since last_ns
  };
  struct Source {
    InstanceHandle_t writer;
    std::int64_t last_ns = 0;
  };
  std::array<Instance, kInstances> instances{};
  std::array<Source, kInstances> sources{};
  int deadline_total = 0;

  bool active() const { return deadline_ns > 0 || lease_ns > 0; }

  // Under the endpoint's lock.
  void note(const InstanceHandle_t& instance, const InstanceHandle_t& writer, std::int64_t now) {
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

}  // namespace

struct EndpointCore::Impl {
  Role role = Role::kReader;
  DataWriter* writer = nullptr;
  DataReader* reader = nullptr;
  Participant::Impl* participant = nullptr;
  std::unique_ptr<TypeSupportHandle> type;
  // Last totals seen, to report changes.
  int deadline = 0, liveliness = 0, incompatible = 0, lost = 0, alive = 0, not_alive = 0;

  // --- wake-up --------------------------------------------------------------------------------
  std::atomic<LoopSignal*> signal{nullptr};
  std::vector<std::shared_ptr<LoopSignal>> signals;  // keeps every attached signal alive
  std::atomic<bool> status_changed{true};            // read the DDS statuses at the next poll
  std::atomic<bool> maybe_data{true};                // direct readers: data may be waiting
  std::atomic<int> callbacks{0};                     // listener calls in progress
  std::atomic<bool> closing{false};

  std::atomic<bool> wake_on_data{true};

  void notify() noexcept {
    if (LoopSignal* s = signal.load(std::memory_order_acquire)) s->notify();
  }
  void notify_data() noexcept {
    if (wake_on_data.load(std::memory_order_relaxed)) notify();
  }

  // --- keep-last-1 readers: samples taken by the DDS thread -----------------------------------
  bool pretake = false;
  std::mutex lock;  // buffer and monitor
  struct Entry {
    void* sample;
    InstanceHandle_t instance;
  };
  std::vector<Entry> pending;  // arrival order, at most one per instance
  std::vector<void*> spare;
  std::atomic<int> pending_count{0};
  int overwritten = 0;  // samples dropped because kInstances instances were already waiting

  Monitor monitor;

  void on_data(DataReader* r) noexcept {
    if (!pretake) {
      maybe_data.store(true);
      notify_data();
      return;
    }
    SampleInfo info;
    void* s = nullptr;
    {
      QuickLock l(lock);
      s = spare_sample();
    }
    bool any = false;
    while (r->take_next_sample(s, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;  // dispose/unregister notifications
      const std::int64_t now = monitor.active() ? mono_ns() : 0;
      QuickLock l(lock);
      if (monitor.active()) monitor.note(info.instance_handle, info.publication_handle, now);
      // Keep last 1 per instance, as the DDS history would: a newer sample of an instance
      // replaces the waiting one (and goes to the back, as DDS orders by arrival).
      auto same = std::find_if(pending.begin(), pending.end(),
                               [&](const Entry& e) { return e.instance == info.instance_handle; });
      void* freed = nullptr;
      if (same != pending.end()) {
        freed = same->sample;
        pending.erase(same);
      } else if (pending.size() >= static_cast<std::size_t>(kInstances)) {
        freed = pending.front().sample;
        pending.erase(pending.begin());
        ++overwritten;
      }
      pending.push_back({s, info.instance_handle});
      pending_count.store(static_cast<int>(pending.size()));
      s = freed ? freed : spare_sample();
      any = true;
    }
    {
      QuickLock l(lock);
      spare.push_back(s);
    }
    if (any) notify_data();
  }

  void on_status() noexcept {
    status_changed.store(true);
    notify();
  }

  void* spare_sample() {
    if (spare.empty()) return type->new_sample();  // only with > 2 concurrent callbacks
    void* s = spare.back();
    spare.pop_back();
    return s;
  }

  // The listeners: only atomics, a futex wake and (keep-last-1 readers) the take into the
  // buffer. No call may outlive the Impl (see the destructor).
  struct CallbackScope {
    Impl& impl;
    bool live;
    explicit CallbackScope(Impl& i) : impl(i) {
      impl.callbacks.fetch_add(1);
      live = !impl.closing.load();
    }
    ~CallbackScope() { impl.callbacks.fetch_sub(1); }
  };
  struct ReaderHook final : DataReaderListener {
    Impl* impl = nullptr;
    void on_data_available(DataReader* r) override {
      CallbackScope c(*impl);
      if (c.live) impl->on_data(r);
    }
    void on_subscription_matched(DataReader*, const SubscriptionMatchedStatus&) override {
      status();
    }
    void on_requested_deadline_missed(DataReader*, const RequestedDeadlineMissedStatus&) override {
      status();
    }
    void on_liveliness_changed(DataReader*, const LivelinessChangedStatus&) override { status(); }
    void on_requested_incompatible_qos(DataReader*,
                                       const RequestedIncompatibleQosStatus&) override {
      status();
    }
    void on_sample_lost(DataReader*, const SampleLostStatus&) override { status(); }
    void status() {
      CallbackScope c(*impl);
      if (c.live) impl->on_status();
    }
  };
  struct WriterHook final : DataWriterListener {
    Impl* impl = nullptr;
    void on_publication_matched(DataWriter*, const PublicationMatchedStatus&) override { status(); }
    void on_offered_deadline_missed(DataWriter*, const OfferedDeadlineMissedStatus&) override {
      status();
    }
    void on_offered_incompatible_qos(DataWriter*, const OfferedIncompatibleQosStatus&) override {
      status();
    }
    void on_liveliness_lost(DataWriter*, const LivelinessLostStatus&) override { status(); }
    void status() {
      CallbackScope c(*impl);
      if (c.live) impl->on_status();
    }
  };
  ReaderHook reader_hook;
  WriterHook writer_hook;
};

EndpointCore::EndpointCore(Participant& participant, Role role, std::string_view topic,
                           TopicKind kind, std::unique_ptr<TypeSupportHandle> type,
                           int history_depth, double deadline_s)
    : impl_(std::make_unique<Impl>()), topic_(participant.topic_name(topic)) {
  auto& p = participant.impl();
  impl_->role = role;
  impl_->participant = &p;
  const std::string who = "node " + participant.config().node_name + ", topic " + topic_ + ": ";
  const std::string type_name = type->type_name();
  if (!p.types.count(type_name)) {
    TypeSupport support(static_cast<TopicDataType*>(type->vendor_type()));
    if (support.register_type(p.participant) != ReturnCode_t::RETCODE_OK)
      throw RuntimeError(who + "cannot register type " + type_name);
    p.types.emplace(type_name, support);
  }
  impl_->type = std::move(type);  // for the reader buffer's samples
  Topic*& t = p.topics[topic_];
  if (!t) {
    t = p.participant->create_topic(topic_, type_name, TOPIC_QOS_DEFAULT);
    if (!t) throw RuntimeError(who + "cannot create the topic with type " + type_name);
  } else if (t->get_type_name() != type_name) {
    throw RuntimeError(who + "already used with type " + t->get_type_name() + ", not " + type_name);
  }
  TopicQos q = qos_for(kind, p.period_s);
  if (role == Role::kReader && history_depth > 0) q.history_depth = history_depth;
  if (role == Role::kReader && deadline_s > 0) q.deadline_s = deadline_s;
  if (!dds_timers()) {
    impl_->monitor.deadline_ns = static_cast<std::int64_t>(q.deadline_s * 1e9);
    if (role == Role::kReader)
      impl_->monitor.lease_ns = static_cast<std::int64_t>(q.liveliness_lease_s * 1e9);
  }
  impl_->reader_hook.impl = impl_.get();
  impl_->writer_hook.impl = impl_.get();
  if (role == Role::kWriter) {
    DataWriterQos wq = p.publisher->get_default_datawriter_qos();
    apply(q, wq);
    if (lean_reliable(q)) {
      wq.reliable_writer_qos().disable_heartbeat_piggyback = true;
      wq.reliable_writer_qos().times.heartbeatPeriod = Duration_t(0.1);
    }
    const StatusMask mask = StatusMask::offered_deadline_missed()
                            << StatusMask::liveliness_lost()
                            << StatusMask::offered_incompatible_qos()
                            << StatusMask::publication_matched();
    impl_->writer = p.publisher->create_datawriter(t, wq, &impl_->writer_hook, mask);
    if (!impl_->writer) throw RuntimeError(who + "cannot create the writer");
  } else {
    DataReaderQos rq = p.subscriber->get_default_datareader_qos();
    apply(q, rq);
    impl_->pretake = q.history_depth == 1;
    if (impl_->pretake) {
      impl_->pending.reserve(kInstances + 1);
      impl_->spare.reserve(kInstances + 2);
      for (int i = 0; i < kInstances + 2; ++i) impl_->spare.push_back(impl_->type->new_sample());
    }
    const StatusMask mask = StatusMask::data_available()
                            << StatusMask::requested_deadline_missed()
                            << StatusMask::liveliness_changed()
                            << StatusMask::requested_incompatible_qos()
                            << StatusMask::subscription_matched() << StatusMask::sample_lost();
    impl_->reader = p.subscriber->create_datareader(t, rq, &impl_->reader_hook, mask);
    if (!impl_->reader) throw RuntimeError(who + "cannot create the reader");
  }
}

EndpointCore::~EndpointCore() {
  // No listener call may outlive the Impl: detach, then wait for calls in progress.
  impl_->closing.store(true);
  if (impl_->writer) impl_->writer->set_listener(nullptr);
  if (impl_->reader) impl_->reader->set_listener(nullptr);
  while (impl_->callbacks.load() != 0) std::this_thread::yield();
  if (impl_->writer) impl_->participant->publisher->delete_datawriter(impl_->writer);
  if (impl_->reader) impl_->participant->subscriber->delete_datareader(impl_->reader);
  for (auto& e : impl_->pending) impl_->type->delete_sample(e.sample);
  for (void* s : impl_->spare) impl_->type->delete_sample(s);
}

bool EndpointCore::wakes_on_data() const noexcept {
  return impl_->wake_on_data.load();
}

void EndpointCore::attach(const std::shared_ptr<LoopSignal>& signal, bool wake_on_data) {
  impl_->wake_on_data.store(wake_on_data);
  impl_->signals.push_back(signal);
  impl_->signal.store(signal.get(), std::memory_order_release);
  signal->notify();  // anything that arrived before the loop watched us
}

bool EndpointCore::readable() const noexcept {
  if (!impl_->reader) return false;
  return impl_->pretake ? impl_->pending_count.load() > 0 : impl_->maybe_data.load();
}

bool EndpointCore::write(const void* sample) noexcept {
  if (!impl_->writer) return false;
  if (impl_->monitor.deadline_ns > 0) {
    const std::int64_t now = mono_ns();
    QuickLock l(impl_->lock);
    impl_->monitor.note(InstanceHandle_t(), InstanceHandle_t(), now);
  }
  return impl_->writer->write(const_cast<void*>(sample));
}

bool EndpointCore::take(void* sample) noexcept {
  auto& s = *impl_;
  if (!s.reader) return false;
  if (s.pretake) {
    if (s.pending_count.load() == 0) return false;
    QuickLock l(s.lock);
    if (s.pending.empty()) return false;
    void* from = s.pending.front().sample;
    s.pending.erase(s.pending.begin());
    s.pending_count.store(static_cast<int>(s.pending.size()));
    s.type->move_sample(sample, from);
    s.spare.push_back(from);
    return true;
  }
  // Nothing arrived since DDS last had nothing: do not ask it. A take from a reliable Fast DDS
  // reader is not cheap (its lock; with this Debian build a gettid() per sample looked at; and a
  // scan over every sample still held behind a sequence gap) and nodes call take() on every loop
  // iteration. Cleared before asking, so a sample that arrives meanwhile sets it again.
  if (!s.maybe_data.exchange(false)) return false;
  SampleInfo info;
  while (s.reader->take_next_sample(sample, &info) == ReturnCode_t::RETCODE_OK)
    if (info.valid_data) {  // skip dispose/unregister notifications
      if (s.monitor.active()) {
        const std::int64_t now = mono_ns();
        QuickLock l(s.lock);
        s.monitor.note(info.instance_handle, info.publication_handle, now);
      }
      s.maybe_data.store(true);  // there may be more
      return true;
    }
  return false;
}

void* EndpointCore::status_condition() noexcept {
  if (impl_->writer) return &impl_->writer->get_statuscondition();
  return &impl_->reader->get_statuscondition();
}

void EndpointCore::poll_events(std::vector<EndpointEvent>& out) {
  using K = EndpointEvent::Kind;
  auto& s = *impl_;
  auto report = [&](K kind, int total, int& last, std::string detail = {}) {
    if (total != last) out.push_back({kind, topic_, total, total - last, std::move(detail)});
    last = total;
  };
  auto report_matched = [&](int current) {
    if (current != matched_)
      out.push_back({current > matched_ ? K::kMatched : K::kUnmatched,
                     topic_,
                     current,
                     current - matched_,
                     {}});
    matched_ = current;
  };
  auto report_alive = [&](int alive, int not_alive) {
    if (alive != s.alive || not_alive != s.not_alive)
      out.push_back({K::kLivelinessChanged, topic_, alive, alive - s.alive,
                     std::to_string(not_alive) + " not alive"});
    s.alive = alive;
    s.not_alive = not_alive;
  };
  // The runtime's deadline and liveliness (no DDS timers): from the sample times.
  if (s.monitor.active()) {
    const std::int64_t now = mono_ns();
    int misses = 0, alive = 0, not_alive = 0;
    {
      QuickLock l(s.lock);
      if (s.monitor.deadline_ns > 0) misses = s.monitor.deadline_misses(now);
      if (s.monitor.lease_ns > 0) s.monitor.liveliness(now, alive, not_alive);
    }
    if (s.monitor.deadline_ns > 0) report(K::kDeadlineMissed, misses, s.deadline);
    if (s.monitor.lease_ns > 0) report_alive(alive, not_alive);
  }
  // DDS statuses: only when DDS signalled a change (each get_*_status takes a DDS lock).
  if (!s.status_changed.exchange(false)) return;
  if (s.writer) {
    if (s.monitor.deadline_ns == 0) {
      OfferedDeadlineMissedStatus d;
      s.writer->get_offered_deadline_missed_status(d);
      report(K::kDeadlineMissed, d.total_count, s.deadline);
    }
    LivelinessLostStatus l;
    s.writer->get_liveliness_lost_status(l);
    report(K::kLivelinessLost, l.total_count, s.liveliness);
    OfferedIncompatibleQosStatus q;
    s.writer->get_offered_incompatible_qos_status(q);
    report(K::kIncompatibleQos, q.total_count, s.incompatible, policy_name(q.last_policy_id));
    PublicationMatchedStatus m;
    s.writer->get_publication_matched_status(m);
    report_matched(m.current_count);
  } else {
    if (s.monitor.deadline_ns == 0) {
      RequestedDeadlineMissedStatus d;
      s.reader->get_requested_deadline_missed_status(d);
      report(K::kDeadlineMissed, d.total_count, s.deadline);
    }
    if (s.monitor.lease_ns == 0) {
      LivelinessChangedStatus l;
      s.reader->get_liveliness_changed_status(l);
      report_alive(l.alive_count, l.not_alive_count);
    }
    RequestedIncompatibleQosStatus q;
    s.reader->get_requested_incompatible_qos_status(q);
    report(K::kIncompatibleQos, q.total_count, s.incompatible, policy_name(q.last_policy_id));
    SampleLostStatus sl;
    s.reader->get_sample_lost_status(sl);
    int overwritten = 0;
    {
      QuickLock l(s.lock);
      overwritten = s.overwritten;
    }
    report(K::kSampleLost, sl.total_count + overwritten, s.lost);
    SubscriptionMatchedStatus m;
    s.reader->get_subscription_matched_status(m);
    report_matched(m.current_count);
  }
}

}  // namespace pkm::runtime::detail
