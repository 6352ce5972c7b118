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

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <map>

#include <fastdds/statistics/dds/domain/DomainParticipant.hpp>
#include <fastdds/statistics/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/statistics/topic_names.hpp>

#include "backend.h"

// The Fast DDS 2.9 backend. How a sample reaches the node thread (the hop latency, see
// bench/README.md "latency"):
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

// A sample's writer as 64 bits: Fast DDS's publication handle is the writer's 16-byte GUID
// (participant prefix and entity id); FNV-1a folds it, never to 0.
std::uint64_t writer_id(const InstanceHandle_t& h) noexcept {
  std::uint64_t x = 1469598103934665603ull;
  for (std::size_t i = 0; i < 16; ++i)
    x = (x ^ static_cast<std::uint8_t>(h.value[i])) * 1099511628211ull;
  return x == 0 ? 1 : x;
}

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

struct FastDdsParticipant final : Participant::Impl {
  // DDS Security's verdicts on remote participants (its authentication callback is the one
  // Fast DDS 2.9 has: a refused permissions document is reported as a failed authentication).
  struct SecurityListener final : DomainParticipantListener {
    FastDdsParticipant* owner = nullptr;
    void onParticipantAuthentication(
        DomainParticipant*,
        eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override {
      using Info = eprosima::fastrtps::rtps::ParticipantAuthenticationInfo;
      if (info.status == Info::UNAUTHORIZED_PARTICIPANT)
        owner->note_refused(
            {hex(info.guid.guidPrefix.value, 12), "authentication or permissions failed"});
    }
  } security_listener;
  DomainParticipant* participant = nullptr;
  Publisher* publisher = nullptr;
  Subscriber* subscriber = nullptr;
  std::map<std::string, Topic*> topics;      // by full name
  std::map<std::string, TypeSupport> types;  // by type name

  explicit FastDdsParticipant(const ParticipantConfig& config) {
    const std::string who = "node " + config.node_name + ": ";
    auto* factory = DomainParticipantFactory::get_instance();
    // Explicit loading (dds-notes.md): relying on FASTDDS_DEFAULT_PROFILES_FILE with default QoS
    // still sent multicast discovery off-host in our check. A host of a multi-host graph hands
    // its generated profiles as text (deploy/).
    const std::string source =
        config.profile_xml.empty() ? config.profile_file : "the generated profiles";
    const ReturnCode_t loaded = config.profile_xml.empty()
                                    ? factory->load_XML_profiles_file(config.profile_file)
                                    : factory->load_XML_profiles_string(config.profile_xml.data(),
                                                                        config.profile_xml.size());
    if (loaded != ReturnCode_t::RETCODE_OK)
      throw RuntimeError(who + "cannot load DDS profiles from " + source);
    DomainParticipantQos qos;
    if (factory->get_participant_qos_from_profile(config.profile_name, qos) !=
        ReturnCode_t::RETCODE_OK)
      throw RuntimeError(who + "no participant profile '" + config.profile_name + "' in " + source);
    // Who this participant is, for `pkmctl topics` and other tools (the built-in
    // DCPSParticipant topic carries it).
    qos.name(config.node_name);
    qos.user_data().data_vec().assign(config.user_data.begin(), config.user_data.end());
    if (config.security.enabled()) add_security(config.security, qos);
    security_listener.owner = this;
    participant = factory->create_participant(
        static_cast<DomainId_t>(config.domain_id), qos,
        config.security.enabled() ? &security_listener : nullptr, StatusMask::none());
    if (!participant)
      throw RuntimeError(who + "cannot create a participant from profile '" + config.profile_name +
                         "' of " + source);
    if (config.statistics) enable_statistics(who);
    publisher = participant->create_publisher(PUBLISHER_QOS_DEFAULT);
    subscriber = participant->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
    if (!publisher || !subscriber)
      throw RuntimeError(who + "cannot create the publisher/subscriber");
  }
  // DDS Security's builtin plugins, configured by participant properties (Fast DDS 2.9 is built
  // with security on Debian 12).
  static void add_security(const SecurityFiles& s, DomainParticipantQos& qos) {
    auto& p = qos.properties().properties();
    auto file = [](const std::string& path) { return "file://" + path; };  // file:///abs/path
    p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
    p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", file(s.identity_ca));
    p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", file(s.certificate));
    p.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", file(s.private_key));
    p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
    p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca",
                   file(s.permissions_ca));
    p.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", file(s.governance));
    p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", file(s.permissions));
    p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  }
  // The statistics topics Fast DDS Monitor shows (graph dds.statistics). The per-sample latency
  // topics are left out: they would cost the loop a write per sample.
  static constexpr const char* kStatisticsTopics[] = {
      eprosima::fastdds::statistics::PUBLICATION_THROUGHPUT_TOPIC,
      eprosima::fastdds::statistics::SUBSCRIPTION_THROUGHPUT_TOPIC,
      eprosima::fastdds::statistics::RTPS_SENT_TOPIC,
      eprosima::fastdds::statistics::RTPS_LOST_TOPIC,
      eprosima::fastdds::statistics::HEARTBEAT_COUNT_TOPIC,
      eprosima::fastdds::statistics::ACKNACK_COUNT_TOPIC,
      eprosima::fastdds::statistics::NACKFRAG_COUNT_TOPIC,
      eprosima::fastdds::statistics::GAP_COUNT_TOPIC,
      eprosima::fastdds::statistics::DATA_COUNT_TOPIC,
      eprosima::fastdds::statistics::RESENT_DATAS_TOPIC,
      eprosima::fastdds::statistics::SAMPLE_DATAS_TOPIC,
      eprosima::fastdds::statistics::PDP_PACKETS_TOPIC,
      eprosima::fastdds::statistics::EDP_PACKETS_TOPIC,
      eprosima::fastdds::statistics::DISCOVERY_TOPIC,
      eprosima::fastdds::statistics::PHYSICAL_DATA_TOPIC};
  eprosima::fastdds::statistics::dds::DomainParticipant* statistics_participant() const {
    return eprosima::fastdds::statistics::dds::DomainParticipant::narrow(participant);
  }
  void enable_statistics(const std::string& who) {
    auto* stats = statistics_participant();
    if (!stats) throw RuntimeError(who + "this Fast DDS has no statistics module");
    for (const char* topic : kStatisticsTopics)
      if (stats->enable_statistics_datawriter(
              topic, eprosima::fastdds::statistics::dds::STATISTICS_DATAWRITER_QOS) !=
          ReturnCode_t::RETCODE_OK)
        throw RuntimeError(who + "cannot enable the statistics topic " + topic);
  }
  // Fast DDS 2.9's delete_contained_entities() deletes the statistics writers while its
  // statistics listener still writes to them: a writer's removal sends an EDP packet, counted by
  // a write to the EDP-packets statistics writer being deleted — the thread waits on itself, or
  // touches freed memory (fixed upstream in 2.10+, Fast DDS PR #4891).
  // disable_statistics_datawriter first takes each writer from the listener, then deletes it:
  // nothing is left to write to. Every topic, also those FASTDDS_STATISTICS may have enabled (a
  // topic not enabled: a no-op). Test:
  // FastDdsStatistics.ParticipantsEndWhileOthersOnTheDomainComeAndGo.
  void disable_statistics() {
    auto* stats = statistics_participant();
    if (!stats) return;
    for (const char* topic : kStatisticsTopics) (void)stats->disable_statistics_datawriter(topic);
    for (const char* topic : {eprosima::fastdds::statistics::HISTORY_LATENCY_TOPIC,
                              eprosima::fastdds::statistics::NETWORK_LATENCY_TOPIC})
      (void)stats->disable_statistics_datawriter(topic);
  }
  ~FastDdsParticipant() override {
    if (participant) {
      disable_statistics();
      participant->delete_contained_entities();
      DomainParticipantFactory::get_instance()->delete_participant(participant);
    }
  }

  std::unique_ptr<EndpointBackend> make_endpoint(EndpointRequest r) override;
};

class FastDdsEndpoint final : public EndpointBackend {
 public:
  FastDdsEndpoint(FastDdsParticipant& p, EndpointRequest r);
  ~FastDdsEndpoint() override;
  bool write(const void* sample) noexcept override;
  bool wait_for_acks(std::chrono::nanoseconds timeout) override;
  bool take(void* sample, std::uint64_t* writer) noexcept override;
  void poll_events(std::vector<EndpointEvent>& out, std::int64_t now_ns) override;
  bool readable() const noexcept override {
    if (!reader_) return false;
    return pretake_ ? pending_count_.load() > 0 : maybe_data_.load();
  }

 private:
  FastDdsParticipant& participant_;
  DataWriter* writer_ = nullptr;
  DataReader* reader_ = nullptr;
  std::unique_ptr<TypeSupportHandle> type_;

  std::atomic<bool> status_changed_{true};  // read the DDS statuses at the next poll
  std::atomic<bool> maybe_data_{true};      // direct readers: data may be waiting
  std::atomic<int> callbacks_{0};           // listener calls in progress
  std::atomic<bool> closing_{false};

  // --- keep-last-1 readers: samples taken by the DDS thread -----------------------------------
  bool pretake_ = false;
  std::mutex lock_;  // buffer and monitor
  struct Entry {
    void* sample;
    InstanceHandle_t instance;
    std::uint64_t writer;
  };
  std::vector<Entry> pending_;  // arrival order, at most one per instance
  std::vector<void*> spare_;
  std::atomic<int> pending_count_{0};
  int overwritten_ = 0;  // samples dropped because kInstances instances were already waiting

  Monitor<InstanceHandle_t> monitor_;

  void on_data(DataReader* r) noexcept;
  void on_status() noexcept {
    status_changed_.store(true);
    notify();
  }
  void* spare_sample() {
    if (spare_.empty()) return type_->new_sample();  // only with > 2 concurrent callbacks
    void* s = spare_.back();
    spare_.pop_back();
    return s;
  }

  // The listeners: only atomics, a futex wake and (keep-last-1 readers) the take into the
  // buffer. No call may outlive the endpoint (see the destructor).
  struct CallbackScope {
    FastDdsEndpoint& e;
    bool live;
    explicit CallbackScope(FastDdsEndpoint& endpoint) : e(endpoint) {
      e.callbacks_.fetch_add(1);
      live = !e.closing_.load();
    }
    ~CallbackScope() { e.callbacks_.fetch_sub(1); }
  };
  struct ReaderHook final : DataReaderListener {
    FastDdsEndpoint* e = nullptr;
    void on_data_available(DataReader* r) override {
      CallbackScope c(*e);
      if (c.live) e->on_data(r);
    }
    void on_subscription_matched(DataReader*, const SubscriptionMatchedStatus& m) override {
      CallbackScope c(*e);
      if (!c.live) return;
      const std::uint64_t id = writer_id(m.last_publication_handle);
      if (m.current_count_change > 0) {
        e->note_participant_key(id, m.last_publication_handle.value);
        e->note_writer_matched(id, hex(m.last_publication_handle.value, 16));
      } else if (m.current_count_change < 0)
        e->note_writer_gone(id);
      e->on_status();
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
      CallbackScope c(*e);
      if (c.live) e->on_status();
    }
  };
  struct WriterHook final : DataWriterListener {
    FastDdsEndpoint* e = nullptr;
    void on_publication_matched(DataWriter*, const PublicationMatchedStatus&) override { status(); }
    void on_offered_deadline_missed(DataWriter*, const OfferedDeadlineMissedStatus&) override {
      status();
    }
    void on_offered_incompatible_qos(DataWriter*, const OfferedIncompatibleQosStatus&) override {
      status();
    }
    void on_liveliness_lost(DataWriter*, const LivelinessLostStatus&) override { status(); }
    void status() {
      CallbackScope c(*e);
      if (c.live) e->on_status();
    }
  };
  ReaderHook reader_hook_;
  WriterHook writer_hook_;
};

void FastDdsEndpoint::on_data(DataReader* r) noexcept {
  if (!pretake_) {
    maybe_data_.store(true);
    notify_data();
    return;
  }
  SampleInfo info;
  void* s = nullptr;
  {
    QuickLock l(lock_);
    s = spare_sample();
  }
  bool any = false;
  while (r->take_next_sample(s, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;  // dispose/unregister notifications
    const std::int64_t now = monitor_.active() ? mono_ns() : 0;
    QuickLock l(lock_);
    if (monitor_.active()) monitor_.note(info.instance_handle, info.publication_handle, now);
    // Keep last 1 per instance, as the DDS history would: a newer sample of an instance
    // replaces the waiting one (and goes to the back, as DDS orders by arrival).
    auto same = std::find_if(pending_.begin(), pending_.end(),
                             [&](const Entry& e) { return e.instance == info.instance_handle; });
    void* freed = nullptr;
    if (same != pending_.end()) {
      freed = same->sample;
      pending_.erase(same);
    } else if (pending_.size() >= static_cast<std::size_t>(kInstances)) {
      freed = pending_.front().sample;
      pending_.erase(pending_.begin());
      ++overwritten_;
    }
    pending_.push_back({s, info.instance_handle, writer_id(info.publication_handle)});
    pending_count_.store(static_cast<int>(pending_.size()));
    s = freed ? freed : spare_sample();
    any = true;
  }
  {
    QuickLock l(lock_);
    spare_.push_back(s);
  }
  if (any) notify_data();
}

std::unique_ptr<EndpointBackend> FastDdsParticipant::make_endpoint(EndpointRequest r) {
  return std::make_unique<FastDdsEndpoint>(*this, std::move(r));
}

FastDdsEndpoint::FastDdsEndpoint(FastDdsParticipant& p, EndpointRequest r)
    : EndpointBackend(r.topic), participant_(p) {
  const std::string& who = r.who;
  const std::string type_name = r.type->type_name();
  if (!p.types.count(type_name)) {
    // No XTypes type object or information (fastddsgen without -typeobject): with Debian 12's
    // fastddsgen 2.3 and Fast DDS 2.9 they break interoperation (deploy/dds/README.md).
    TypeSupport support(static_cast<TopicDataType*>(r.type->vendor_type()));
    if (support.register_type(p.participant) != ReturnCode_t::RETCODE_OK)
      throw RuntimeError(who + "cannot register type " + type_name);
    p.types.emplace(type_name, support);
  }
  type_ = std::move(r.type);  // for the reader buffer's samples
  Topic*& t = p.topics[topic_];
  if (!t) {
    t = p.participant->create_topic(topic_, type_name, TOPIC_QOS_DEFAULT);
    if (!t) throw RuntimeError(who + "cannot create the topic with type " + type_name);
  } else if (t->get_type_name() != type_name) {
    throw RuntimeError(who + "already used with type " + t->get_type_name() + ", not " + type_name);
  }
  const TopicQos& q = r.qos;
  configure(monitor_, r);
  reader_hook_.e = this;
  writer_hook_.e = this;
  if (r.role == EndpointCore::Role::kWriter) {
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
    writer_ = p.publisher->create_datawriter(t, wq, &writer_hook_, mask);
    if (!writer_) throw RuntimeError(who + "cannot create the writer");
  } else {
    DataReaderQos rq = p.subscriber->get_default_datareader_qos();
    apply(q, rq);
    pretake_ = q.history_depth == 1;
    if (pretake_) {
      pending_.reserve(kInstances + 1);
      spare_.reserve(kInstances + 2);
      for (int i = 0; i < kInstances + 2; ++i) spare_.push_back(type_->new_sample());
    }
    const StatusMask mask = StatusMask::data_available()
                            << StatusMask::requested_deadline_missed()
                            << StatusMask::liveliness_changed()
                            << StatusMask::requested_incompatible_qos()
                            << StatusMask::subscription_matched() << StatusMask::sample_lost();
    reader_ = p.subscriber->create_datareader(t, rq, &reader_hook_, mask);
    if (!reader_) throw RuntimeError(who + "cannot create the reader");
  }
}

FastDdsEndpoint::~FastDdsEndpoint() {
  // No listener call may outlive the endpoint: detach, then wait for calls in progress.
  closing_.store(true);
  if (writer_) writer_->set_listener(nullptr);
  if (reader_) reader_->set_listener(nullptr);
  // Sleep, not yield: the listener call may be in a thread of lower SCHED_FIFO priority on this
  // CPU, which a yield never lets run (node_loop.cc, run()).
  while (callbacks_.load() != 0) std::this_thread::sleep_for(std::chrono::microseconds(50));
  if (writer_) participant_.publisher->delete_datawriter(writer_);
  if (reader_) participant_.subscriber->delete_datareader(reader_);
  for (auto& e : pending_) type_->delete_sample(e.sample);
  for (void* s : spare_) type_->delete_sample(s);
}

bool FastDdsEndpoint::write(const void* sample) noexcept {
  if (!writer_) return false;
  if (monitor_.deadline_ns > 0) {
    const std::int64_t now = mono_ns();
    QuickLock l(lock_);
    monitor_.note(InstanceHandle_t(), InstanceHandle_t(), now);
  }
  return writer_->write(const_cast<void*>(sample));
}

bool FastDdsEndpoint::wait_for_acks(std::chrono::nanoseconds timeout) {
  if (!writer_) return false;
  const auto ns = timeout.count();
  return writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(
             static_cast<std::int32_t>(ns / 1000000000),
             static_cast<std::uint32_t>(ns % 1000000000))) == ReturnCode_t::RETCODE_OK;
}

bool FastDdsEndpoint::take(void* sample, std::uint64_t* writer) noexcept {
  if (!reader_) return false;
  if (pretake_) {
    if (pending_count_.load() == 0) return false;
    QuickLock l(lock_);
    if (pending_.empty()) return false;
    void* from = pending_.front().sample;
    if (writer) *writer = pending_.front().writer;
    pending_.erase(pending_.begin());
    pending_count_.store(static_cast<int>(pending_.size()));
    type_->move_sample(sample, from);
    spare_.push_back(from);
    return true;
  }
  // Nothing arrived since DDS last had nothing: do not ask it. A take from a reliable Fast DDS
  // reader is not cheap (its lock; with this Debian build a gettid() per sample looked at; and a
  // scan over every sample still held behind a sequence gap) and nodes call take() on every loop
  // iteration. Cleared before asking, so a sample that arrives meanwhile sets it again.
  if (!maybe_data_.exchange(false)) return false;
  SampleInfo info;
  while (reader_->take_next_sample(sample, &info) == ReturnCode_t::RETCODE_OK)
    if (info.valid_data) {  // skip dispose/unregister notifications
      if (writer) *writer = writer_id(info.publication_handle);
      if (monitor_.active()) {
        const std::int64_t now = mono_ns();
        QuickLock l(lock_);
        monitor_.note(info.instance_handle, info.publication_handle, now);
      }
      maybe_data_.store(true);  // there may be more
      return true;
    }
  return false;
}

void FastDdsEndpoint::poll_events(std::vector<EndpointEvent>& out, std::int64_t now_ns) {
  report_monitor(out, monitor_, &lock_, now_ns);
  // DDS statuses: only when DDS signalled a change (each get_*_status takes a DDS lock).
  if (!status_changed_.exchange(false)) return;
  if (writer_) {
    if (monitor_.deadline_ns == 0) {
      OfferedDeadlineMissedStatus d;
      writer_->get_offered_deadline_missed_status(d);
      report(out, Kind::kDeadlineMissed, d.total_count, deadline_);
    }
    LivelinessLostStatus l;
    writer_->get_liveliness_lost_status(l);
    report(out, Kind::kLivelinessLost, l.total_count, liveliness_);
    OfferedIncompatibleQosStatus q;
    writer_->get_offered_incompatible_qos_status(q);
    report(out, Kind::kIncompatibleQos, q.total_count, incompatible_,
           policy_name(q.last_policy_id));
    PublicationMatchedStatus m;
    writer_->get_publication_matched_status(m);
    report_matched(out, m.current_count);
  } else {
    if (monitor_.deadline_ns == 0) {
      RequestedDeadlineMissedStatus d;
      reader_->get_requested_deadline_missed_status(d);
      report(out, Kind::kDeadlineMissed, d.total_count, deadline_);
    }
    if (monitor_.lease_ns == 0) {
      LivelinessChangedStatus l;
      reader_->get_liveliness_changed_status(l);
      report_alive(out, l.alive_count, l.not_alive_count);
    }
    RequestedIncompatibleQosStatus q;
    reader_->get_requested_incompatible_qos_status(q);
    report(out, Kind::kIncompatibleQos, q.total_count, incompatible_,
           policy_name(q.last_policy_id));
    SampleLostStatus sl;
    reader_->get_sample_lost_status(sl);
    int overwritten = 0;
    {
      QuickLock l(lock_);
      overwritten = overwritten_;
    }
    report(out, Kind::kSampleLost, sl.total_count + overwritten, lost_);
    SubscriptionMatchedStatus m;
    reader_->get_subscription_matched_status(m);
    report_matched(out, m.current_count);
  }
}

}  // namespace

std::unique_ptr<Participant::Impl> make_fastdds_participant(const ParticipantConfig& config) {
  return std::make_unique<FastDdsParticipant>(config);
}

}  // namespace pkm::runtime::detail

// --- Discovery (discovery.h): the participant listener's discovery callbacks ---------------------
namespace pkm::runtime::detail {
namespace {

std::string guid_prefix_hex(const eprosima::fastrtps::rtps::GUID_t& g) {
  return hex(g.guidPrefix.value, 12);
}
std::string guid_hex(const eprosima::fastrtps::rtps::GUID_t& g) {
  unsigned char v[16];
  std::memcpy(v, g.guidPrefix.value, 12);
  std::memcpy(v + 12, g.entityId.value, 4);
  return hex(v, 16);
}
double seconds(const eprosima::fastrtps::Duration_t& d) {
  return d == eprosima::fastrtps::c_TimeInfinite ? 0.0 : d.to_ns() * 1e-9;
}

template <class ProxyData>
DiscoveredEndpoint endpoint_of(const ProxyData& data, bool writer) {
  DiscoveredEndpoint e;
  e.participant_guid = guid_prefix_hex(data.guid());
  e.writer = writer;
  e.topic = data.topicName().c_str();
  e.type = data.typeName().c_str();
  const auto& q = data.m_qos;
  e.reliability = q.m_reliability.kind == RELIABLE_RELIABILITY_QOS ? "reliable" : "best-effort";
  e.durability = q.m_durability.kind == VOLATILE_DURABILITY_QOS          ? "volatile"
                 : q.m_durability.kind == TRANSIENT_LOCAL_DURABILITY_QOS ? "transient-local"
                 : q.m_durability.kind == TRANSIENT_DURABILITY_QOS       ? "transient"
                                                                         : "persistent";
  e.deadline_s = seconds(q.m_deadline.period);
  e.liveliness_lease_s = seconds(q.m_liveliness.lease_duration);
  return e;
}

struct FastDdsDiscovery final : DiscoveryImpl, DomainParticipantListener {
  DomainParticipant* participant = nullptr;

  explicit FastDdsDiscovery(const ParticipantConfig& config) {
    const std::string who = "node " + config.node_name + ": ";
    auto* factory = DomainParticipantFactory::get_instance();
    const ReturnCode_t loaded = config.profile_xml.empty()
                                    ? factory->load_XML_profiles_file(config.profile_file)
                                    : factory->load_XML_profiles_string(config.profile_xml.data(),
                                                                        config.profile_xml.size());
    DomainParticipantQos qos;
    if (loaded != ReturnCode_t::RETCODE_OK ||
        factory->get_participant_qos_from_profile(config.profile_name, qos) !=
            ReturnCode_t::RETCODE_OK)
      throw RuntimeError(who + "no participant profile '" + config.profile_name + "'");
    qos.name(config.node_name);
    qos.user_data().data_vec().assign(config.user_data.begin(), config.user_data.end());
    // In a secure cell, discovery hears only authenticated participants: as the node it serves.
    if (config.security.enabled()) FastDdsParticipant::add_security(config.security, qos);
    participant = factory->create_participant(static_cast<DomainId_t>(config.domain_id), qos, this);
    if (!participant) throw RuntimeError(who + "cannot create a discovery participant");
    std::lock_guard<std::mutex> l(m);
    own_guid = guid_prefix_hex(participant->guid());
  }
  ~FastDdsDiscovery() override {
    if (participant) DomainParticipantFactory::get_instance()->delete_participant(participant);
  }

  void on_participant_discovery(
      DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
    const std::string guid = guid_prefix_hex(info.info.m_guid);
    std::lock_guard<std::mutex> l(m);
    if (info.status == Status::REMOVED_PARTICIPANT || info.status == Status::DROPPED_PARTICIPANT) {
      participants.erase(guid);
      return;
    }
    DiscoveredParticipant p;
    p.guid = guid;
    p.vendor =
        vendor_name(info.info.m_guid.guidPrefix.value[0], info.info.m_guid.guidPrefix.value[1]);
    p.name = info.info.m_participantName.c_str();
    const auto& data = info.info.m_userData.data_vec();
    p.user_data.assign(data.begin(), data.end());
    participants[guid] = p;
  }
  void on_publisher_discovery(DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    std::lock_guard<std::mutex> l(m);
    if (info.status == eprosima::fastrtps::rtps::WriterDiscoveryInfo::REMOVED_WRITER)
      writers.erase(guid_hex(info.info.guid()));
    else
      writers[guid_hex(info.info.guid())] = endpoint_of(info.info, true);
  }
  void on_subscriber_discovery(DomainParticipant*,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    std::lock_guard<std::mutex> l(m);
    if (info.status == eprosima::fastrtps::rtps::ReaderDiscoveryInfo::REMOVED_READER)
      readers.erase(guid_hex(info.info.guid()));
    else
      readers[guid_hex(info.info.guid())] = endpoint_of(info.info, false);
  }
};

}  // namespace

std::unique_ptr<DiscoveryImpl> make_fastdds_discovery(const ParticipantConfig& config) {
  return std::make_unique<FastDdsDiscovery>(config);
}

}  // namespace pkm::runtime::detail
