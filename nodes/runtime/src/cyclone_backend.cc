// The Cyclone DDS 0.10 backend (C API; Debian 12 has no Cyclone C++ binding). Node code keeps
// the pkm::msg classes: each endpoint copies between them and idlc's C type of the same IDL
// struct (message_traits.cc), into a sample buffer it owns — no allocation by our code.
// How a sample reaches the node thread:
//  - Every endpoint has a Cyclone listener: data_available and the status callbacks set a flag and
//    notify the LoopSignal of the NodeLoop that watches it (one futex word), as on Fast DDS.
//  - take() asks Cyclone only when data arrived since it last had none (dds_take copies the
//    sample into the endpoint's C buffer; a Cyclone take is one short lock of the reader cache).
//  - DEADLINE and liveliness of the loop topics: the runtime's Monitor (backend.h), as on Fast
//    DDS; PKM_DDS_TIMERS=1 sets the DDS policies instead.
//  - The loop topics (state, effort, command) between endpoints of one process go by the
//    runtime's intra-process delivery (local_delivery.h): the writer copies its C sample into each
//    local reader's queue in its own thread; DDS carries the sample only to readers in other
//    processes (none matched: no dds_write at all). Their endpoints ignore the process's own DDS
//    traffic (IGNORELOCAL_PROCESS), so no sample arrives twice.
// The participant's configuration is an explicit Cyclone XML file (loopback only by default:
// deploy/dds/cyclone_loopback.xml), given to dds_create_domain — never CYCLONEDDS_URI's.
#include <dds/dds.h>

#include <chrono>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>

#include "backend.h"
#include "local_delivery.h"

namespace pkm::runtime::detail {
namespace {

// One Cyclone domain per domain id and process, created from our configuration before the first
// participant on it and deleted with the last (dds_create_domain refuses a second one).
class Domains {
 public:
  static Domains& instance() {
    static Domains d;
    return d;
  }
  // `config_file`, or the configuration itself when `config_xml` is set (a host's, generated).
  dds_entity_t acquire(int id, const std::string& config_file, const std::string& config_xml,
                       const std::string& who) {
    std::lock_guard<std::mutex> l(m_);
    auto& e = domains_[id];
    const std::string config = config_xml.empty() ? config_file : config_xml;
    const std::string source = config_xml.empty() ? config_file : "the generated configuration";
    if (e.users++ == 0) {
      // dds_create_domain takes a file URI or the XML text itself.
      const std::string uri = config_xml.empty()
                                  ? "file://" + std::filesystem::absolute(config_file).string()
                                  : config_xml;
      e.handle = dds_create_domain(static_cast<dds_domainid_t>(id), uri.c_str());
      if (e.handle < 0) {
        e.users = 0;
        throw RuntimeError(who + "cannot create Cyclone DDS domain " + std::to_string(id) +
                           " from " + source + ": " + dds_strretcode(e.handle));
      }
      e.config = config;
    } else if (e.config != config) {
      --e.users;
      throw RuntimeError(who + "Cyclone DDS domain " + std::to_string(id) +
                         " already runs with another configuration than " + source);
    }
    return e.handle;
  }
  void release(int id) {
    std::lock_guard<std::mutex> l(m_);
    auto it = domains_.find(id);
    if (it == domains_.end()) return;
    if (--it->second.users == 0) {
      dds_delete(it->second.handle);
      domains_.erase(it);
    }
  }

 private:
  struct Entry {
    dds_entity_t handle = 0;
    int users = 0;
    std::string config;
  };
  std::mutex m_;
  std::map<int, Entry> domains_;
};

std::string policy_name(std::uint32_t id) {
  switch (static_cast<dds_qos_policy_id_t>(id)) {
    case DDS_RELIABILITY_QOS_POLICY_ID:
      return "RELIABILITY";
    case DDS_DURABILITY_QOS_POLICY_ID:
      return "DURABILITY";
    case DDS_DEADLINE_QOS_POLICY_ID:
      return "DEADLINE";
    case DDS_LIVELINESS_QOS_POLICY_ID:
      return "LIVELINESS";
    case DDS_HISTORY_QOS_POLICY_ID:
      return "HISTORY";
    case DDS_OWNERSHIP_QOS_POLICY_ID:
      return "OWNERSHIP";
    case DDS_DATA_REPRESENTATION_QOS_POLICY_ID:
      return "DATA_REPRESENTATION";
    case DDS_TYPE_CONSISTENCY_ENFORCEMENT_QOS_POLICY_ID:
      return "TYPE_CONSISTENCY";
    default:
      return "policy " + std::to_string(static_cast<int>(id));
  }
}

struct QosDeleter {
  void operator()(dds_qos_t* q) const { dds_delete_qos(q); }
};

std::unique_ptr<dds_qos_t, QosDeleter> make_qos(const TopicQos& t) {
  std::unique_ptr<dds_qos_t, QosDeleter> q(dds_create_qos());
  dds_qset_reliability(q.get(),
                       t.reliability == Reliability::kReliable ? DDS_RELIABILITY_RELIABLE
                                                               : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_MSECS(100));
  dds_qset_durability(q.get(), t.durability == Durability::kTransientLocal
                                   ? DDS_DURABILITY_TRANSIENT_LOCAL
                                   : DDS_DURABILITY_VOLATILE);
  const dds_history_kind_t history =
      t.history_depth > 0 ? DDS_HISTORY_KEEP_LAST : DDS_HISTORY_KEEP_ALL;
  const int32_t depth = t.history_depth > 0 ? t.history_depth : DDS_LENGTH_UNLIMITED;
  dds_qset_history(q.get(), history, depth);
  // What a late-joining reader of a transient-local topic gets is the durability service's
  // history in Cyclone (default: keep last 1), not the writer's: make it the same, or a
  // controller joining after the trajectory started would get only the newest setpoint.
  if (t.durability == Durability::kTransientLocal)
    dds_qset_durability_service(q.get(), 0, history, depth, DDS_LENGTH_UNLIMITED,
                                DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  if (dds_timers()) {
    if (t.deadline_s > 0)
      dds_qset_deadline(q.get(), static_cast<dds_duration_t>(t.deadline_s * 1e9));
    if (t.liveliness_lease_s > 0)
      dds_qset_liveliness(q.get(), DDS_LIVELINESS_AUTOMATIC,
                          static_cast<dds_duration_t>(t.liveliness_lease_s * 1e9));
  }
  return q;
}

// DDS Security's builtin plugins, configured by participant QoS properties; Debian 12 installs
// the plugin libraries beside libddsc, outside the loader's path (PKM_CYCLONE_SECURITY_DIR).
void add_security(const SecurityFiles& s, dds_qos_t* qos) {
  auto file = [](const std::string& path) { return "file:" + path; };
  auto library = [](const char* name) {
    return std::string(PKM_CYCLONE_SECURITY_DIR) + "/lib" + name + ".so";
  };
  const std::pair<std::string, std::string> props[] = {
      {"dds.sec.auth.library.path", library("dds_security_auth")},
      {"dds.sec.auth.library.init", "init_authentication"},
      {"dds.sec.auth.library.finalize", "finalize_authentication"},
      {"dds.sec.auth.identity_ca", file(s.identity_ca)},
      {"dds.sec.auth.identity_certificate", file(s.certificate)},
      {"dds.sec.auth.private_key", file(s.private_key)},
      {"dds.sec.access.library.path", library("dds_security_ac")},
      {"dds.sec.access.library.init", "init_access_control"},
      {"dds.sec.access.library.finalize", "finalize_access_control"},
      {"dds.sec.access.permissions_ca", file(s.permissions_ca)},
      {"dds.sec.access.governance", file(s.governance)},
      {"dds.sec.access.permissions", file(s.permissions)},
      {"dds.sec.crypto.library.path", library("dds_security_crypto")},
      {"dds.sec.crypto.library.init", "init_crypto"},
      {"dds.sec.crypto.library.finalize", "finalize_crypto"},
  };
  for (const auto& [name, value] : props) dds_qset_prop(qos, name.c_str(), value.c_str());
}

// A participant on config's domain (the domain made from its configuration first), named and
// with its USER_DATA: who it is, for `pkmctl topics` and other tools (DCPSParticipant).
dds_entity_t create_participant(const ParticipantConfig& config, const std::string& who) {
  const int domain_id = config.domain_id;
  Domains::instance().acquire(domain_id, config.profile_file, config.profile_xml, who);
  std::unique_ptr<dds_qos_t, QosDeleter> qos(dds_create_qos());
  dds_qset_entity_name(qos.get(), config.node_name.c_str());
  if (!config.user_data.empty())
    dds_qset_userdata(qos.get(), config.user_data.data(), config.user_data.size());
  if (config.security.enabled()) add_security(config.security, qos.get());
  const dds_entity_t participant =
      dds_create_participant(static_cast<dds_domainid_t>(domain_id), qos.get(), nullptr);
  if (participant < 0) {
    Domains::instance().release(domain_id);
    throw RuntimeError(who + "cannot create a Cyclone DDS participant on domain " +
                       std::to_string(domain_id) + ": " + dds_strretcode(participant));
  }
  return participant;
}

struct CycloneParticipant;

// Who DDS Security refused, as Cyclone 0.10 says it: it has no callback for it, only its log
// ("fsm: Could not get remote participant <guid> permissions from plugin: …"). A secure
// participant installs this process-wide log sink (once); it writes every message to stderr as
// the default sink does, and turns those naming a remote participant's failed permissions,
// authentication or handshake into refusals of every secure participant of the process.
class RefusalLog {
 public:
  static RefusalLog& instance() {
    static RefusalLog log;
    return log;
  }
  void add(CycloneParticipant* p) {
    std::lock_guard<std::mutex> l(lock_);
    if (!installed_) {
      dds_set_log_sink(&RefusalLog::sink, this);
      installed_ = true;
    }
    participants_.push_back(p);
  }
  // The last one gone, Cyclone's own sink again (set outside the lock: dds_set_log_sink waits
  // for every thread, and one may be in sink() waiting for the lock).
  void remove(CycloneParticipant* p) {
    bool last = false;
    {
      std::lock_guard<std::mutex> l(lock_);
      participants_.erase(std::remove(participants_.begin(), participants_.end(), p),
                          participants_.end());
      last = participants_.empty() && installed_;
      if (last) installed_ = false;
    }
    if (last) dds_set_log_sink(nullptr, nullptr);
  }

 private:
  static void sink(void* self, const dds_log_data_t* d) {
    std::fwrite(d->message, 1, d->size, stderr);
    if (d->size == 0 || d->message[d->size - 1] != '\n') std::fputc('\n', stderr);
    static_cast<RefusalLog*>(self)->note(d);
  }
  void note(const dds_log_data_t* d);

  std::mutex lock_;
  bool installed_ = false;
  std::vector<CycloneParticipant*> participants_;
};

struct CycloneParticipant final : Participant::Impl {
  int domain_id = 0;
  bool secure = false;
  dds_entity_t participant = 0;
  struct TopicEntry {
    dds_entity_t handle;
    std::string type_name;
  };
  std::map<std::string, TopicEntry> topics;  // by full name

  explicit CycloneParticipant(const ParticipantConfig& config)
      : domain_id(config.domain_id), secure(config.security.enabled()) {
    const std::string who = "node " + config.node_name + ": ";
    if (secure) RefusalLog::instance().add(this);  // before: the handshakes start at creation
    try {
      participant = create_participant(config, who);
    } catch (...) {
      if (secure) RefusalLog::instance().remove(this);
      throw;
    }
  }
  ~CycloneParticipant() override {
    if (secure) RefusalLog::instance().remove(this);
    dds_delete(participant);
    Domains::instance().release(domain_id);
  }

  dds_entity_t topic(const std::string& name, const TypeSupportHandle& type,
                     const std::string& who) {
    auto it = topics.find(name);
    if (it != topics.end()) {
      if (it->second.type_name != type.type_name())
        throw RuntimeError(who + "already used with type " + it->second.type_name + ", not " +
                           type.type_name());
      return it->second.handle;
    }
    const auto* desc = static_cast<const dds_topic_descriptor_t*>(type.cyclone_descriptor());
    const dds_entity_t t = dds_create_topic(participant, desc, name.c_str(), nullptr, nullptr);
    if (t < 0)
      throw RuntimeError(who + "cannot create the topic with type " + type.type_name() + ": " +
                         dds_strretcode(t));
    topics.emplace(name, TopicEntry{t, type.type_name()});
    return t;
  }

  std::unique_ptr<EndpointBackend> make_endpoint(EndpointRequest r) override;
};

void RefusalLog::note(const dds_log_data_t* d) {
  const std::string_view text(d->message, d->size);  // the message, without the log's header
  const auto at = text.find("remote participant ");
  if (at == std::string_view::npos) return;
  const bool permissions = text.find("permissions") != std::string_view::npos;
  const bool handshake = text.find("andshake") != std::string_view::npos;
  if (!permissions && !handshake && text.find("uthenticat") == std::string_view::npos) return;
  const auto from = at + 19;
  const std::string guid(text.substr(from, text.find(' ', from) - from));
  // What failed, and the last clause of the plugin's reason ("… Verify error: self-signed
  // certificate").
  const std::string_view line = text.substr(0, text.find_first_of("\r\n"));
  const auto last = line.rfind(": ");
  std::string why = permissions ? "permissions failed"
                    : handshake ? "handshake failed"
                                : "authentication failed";
  if (last != std::string_view::npos) why += " (" + std::string(line.substr(last + 2)) + ")";
  std::lock_guard<std::mutex> l(lock_);
  // Every secure participant of the process (a node has one): the message's domid is not
  // reliable on Debian 12's Cyclone (seen: text bytes).
  for (auto* p : participants_) p->note_refused({guid, why});
}

class CycloneEndpoint final : public EndpointBackend, public LocalSink {
 public:
  CycloneEndpoint(CycloneParticipant& p, EndpointRequest r);
  ~CycloneEndpoint() override;
  bool write(const void* sample) noexcept override;
  bool wait_for_acks(std::chrono::nanoseconds timeout) override;
  bool take(void* sample, std::uint64_t* writer) noexcept override;
  void poll_events(std::vector<EndpointEvent>& out, std::int64_t now_ns) override;
  bool readable() const noexcept override {
    return reader_ > 0 && (maybe_data_.load() || maybe_local_.load());
  }
  int local_matched() const noexcept override {
    if (!local_) return 0;
    return writer_ > 0 ? local_->readers() : local_writers_.load();
  }
  // The matched writer's built-in publication data has its GUID (the key).
  std::string writer_guid(std::uint64_t writer) const override {
    if (reader_ <= 0) return {};
    std::array<unsigned char, 16> local{};
    if (local_ && local_->writer_guid(writer, local)) return hex(local.data(), 16);
    dds_builtintopic_endpoint_t* w = dds_get_matched_publication_data(reader_, writer);
    if (!w) return {};
    std::string guid = hex(w->key.v, 16);
    dds_builtintopic_free_endpoint(w);
    return guid;
  }

 protected:
  // Cyclone calls listeners with no entity lock held (the reader's own take works in it), in the
  // receive thread that delivered the sample: the node's cycle may run there.
  bool runs_inline() const noexcept override { return true; }

 private:
  // --- intra-process delivery (LocalSink: a local writer calls these) ------------------------
  void deliver(const void* record, std::uint64_t writer) noexcept override {
    local_queue_->push(record, writer);
    maybe_local_.store(true);
    notify_data();
  }
  void local_writer_matched(std::uint64_t writer, const unsigned char* guid) override {
    note_participant_key(writer, guid);
    local_writers_.fetch_add(1);
    on_status();
  }
  void local_writer_gone(std::uint64_t writer) override {
    local_writers_.fetch_sub(1);
    note_writer_gone(writer);
    on_status();
  }
  void join_local_channel(const CycloneParticipant& p, const EndpointRequest& r);

  std::shared_ptr<LocalChannel> local_;      // null: this topic goes by DDS alone
  std::unique_ptr<LocalQueue> local_queue_;  // (readers) samples from local writers
  std::uint64_t local_id_ = 0;               // (writers) the id local readers know it by
  std::atomic<int> local_writers_{0};        // (readers) matched local writers
  std::atomic<int> remote_readers_{1};       // (writers) matched DDS readers (other processes)
  int local_readers_seen_ = 0;               // (writers) local readers at the last poll_events

  dds_entity_t writer_ = 0;
  dds_entity_t reader_ = 0;
  std::unique_ptr<TypeSupportHandle> type_;
  // idlc's C sample, converted from/to the pkm::msg sample (one endpoint is used by one thread).
  std::unique_ptr<std::max_align_t[]> c_sample_;
  std::size_t sample_size_ = 0;  // of the C type (the local queues' records)

  std::atomic<bool> status_changed_{true};  // read the statuses at the next poll
  std::atomic<bool> maybe_data_{true};      // data may be waiting in the DDS reader
  std::atomic<bool> maybe_local_{false};    // a local writer may have delivered (local_queue_)

  // Touched only by the thread using the endpoint (listeners only set flags; a node's cycle
  // never runs concurrently with itself): no lock.
  Monitor<dds_instance_handle_t> monitor_;

  void on_status() noexcept {
    status_changed_.store(true);
    notify();
  }
  static CycloneEndpoint* self(void* arg) { return static_cast<CycloneEndpoint*>(arg); }
};

std::unique_ptr<EndpointBackend> CycloneParticipant::make_endpoint(EndpointRequest r) {
  return std::make_unique<CycloneEndpoint>(*this, std::move(r));
}

CycloneEndpoint::CycloneEndpoint(CycloneParticipant& p, EndpointRequest r)
    : EndpointBackend(r.topic), type_(std::move(r.type)) {
  const std::string& who = r.who;
  const dds_entity_t topic = p.topic(topic_, *type_, who);
  const auto* desc = static_cast<const dds_topic_descriptor_t*>(type_->cyclone_descriptor());
  sample_size_ = desc->m_size;
  c_sample_.reset(new std::max_align_t[(desc->m_size + sizeof(std::max_align_t) - 1) /
                                           sizeof(std::max_align_t) +
                                       1]());
  configure(monitor_, r);
  const auto qos = make_qos(r.qos);
  const bool local = local_delivery_enabled() && !dds_timers() &&
                     (r.kind == TopicKind::kState || r.kind == TopicKind::kEffort ||
                      r.kind == TopicKind::kCommand);
  if (local) dds_qset_ignorelocal(qos.get(), DDS_IGNORELOCAL_PROCESS);
  dds_listener_t* listener = dds_create_listener(this);
  // Listener callbacks run on Cyclone's threads; dds_set_listener(NULL) in the destructor waits
  // for a callback in progress, so none outlives the endpoint.
  if (r.role == EndpointCore::Role::kWriter) {
    dds_lset_publication_matched(
        listener, [](dds_entity_t, dds_publication_matched_status_t m, void* a) {
          self(a)->remote_readers_.store(static_cast<int>(m.current_count));
          self(a)->on_status();
        });
    dds_lset_offered_deadline_missed(
        listener,
        [](dds_entity_t, dds_offered_deadline_missed_status_t, void* a) { self(a)->on_status(); });
    dds_lset_offered_incompatible_qos(
        listener,
        [](dds_entity_t, dds_offered_incompatible_qos_status_t, void* a) { self(a)->on_status(); });
    dds_lset_liveliness_lost(listener, [](dds_entity_t, dds_liveliness_lost_status_t, void* a) {
      self(a)->on_status();
    });
    writer_ = dds_create_writer(p.participant, topic, qos.get(), listener);
    dds_delete_listener(listener);
    if (writer_ < 0)
      throw RuntimeError(who + "cannot create the writer: " + dds_strretcode(writer_));
  } else {
    dds_lset_data_available(listener, [](dds_entity_t, void* a) {
      auto* e = self(a);
      e->maybe_data_.store(true);
      e->notify_data();
    });
    // Each match or unmatch calls it once (the status' changes are reset after the call).
    dds_lset_subscription_matched(
        listener, [](dds_entity_t reader, dds_subscription_matched_status_t m, void* a) {
          if (m.current_count_change < 0) self(a)->note_writer_gone(m.last_publication_handle);
          if (m.current_count_change > 0) {
            // Listeners run with no entity lock held: the matched writer's data may be read.
            if (dds_builtintopic_endpoint_t* w =
                    dds_get_matched_publication_data(reader, m.last_publication_handle)) {
              self(a)->note_participant_key(m.last_publication_handle, w->key.v);
              dds_builtintopic_free_endpoint(w);
            }
          }
          self(a)->on_status();
        });
    dds_lset_requested_deadline_missed(
        listener, [](dds_entity_t, dds_requested_deadline_missed_status_t, void* a) {
          self(a)->on_status();
        });
    dds_lset_liveliness_changed(listener, [](dds_entity_t, dds_liveliness_changed_status_t,
                                             void* a) { self(a)->on_status(); });
    dds_lset_requested_incompatible_qos(
        listener, [](dds_entity_t, dds_requested_incompatible_qos_status_t, void* a) {
          self(a)->on_status();
        });
    dds_lset_sample_lost(
        listener, [](dds_entity_t, dds_sample_lost_status_t, void* a) { self(a)->on_status(); });
    reader_ = dds_create_reader(p.participant, topic, qos.get(), listener);
    dds_delete_listener(listener);
    if (reader_ < 0)
      throw RuntimeError(who + "cannot create the reader: " + dds_strretcode(reader_));
  }
  if (local) join_local_channel(p, r);
}

void CycloneEndpoint::join_local_channel(const CycloneParticipant& p, const EndpointRequest& r) {
  local_ = local_channel(p.domain_id, topic_, type_->type_name());
  if (writer_ > 0) {
    dds_publication_matched_status_t m{};
    dds_get_publication_matched_status(writer_, &m);
    remote_readers_.store(static_cast<int>(m.current_count));
    LocalChannel::WriterInfo info;
    dds_instance_handle_t id = 0;
    dds_guid_t guid{};
    if (dds_get_instance_handle(writer_, &id) != DDS_RETCODE_OK ||
        dds_get_guid(writer_, &guid) != DDS_RETCODE_OK)
      throw RuntimeError(r.who + "cannot get the writer's handle and GUID");
    local_id_ = info.id = id;
    std::memcpy(info.guid.data(), guid.v, 16);
    local_->add_writer(info);
  } else {
    // As deep as the reader's DDS history (a recorder's deep queue included).
    local_queue_ = std::make_unique<LocalQueue>(
        static_cast<std::size_t>(r.qos.history_depth > 0 ? r.qos.history_depth : 64), sample_size_);
    local_->add_reader(this);
  }
}

CycloneEndpoint::~CycloneEndpoint() {
  if (local_ && local_queue_) local_->remove_reader(this);  // waits for a delivery under way
  if (local_ && local_id_ != 0) local_->remove_writer(local_id_);
  const dds_entity_t e = writer_ > 0 ? writer_ : reader_;
  if (e > 0) {
    dds_set_listener(e, nullptr);  // waits for a listener call in progress
    dds_delete(e);
  }
}

bool CycloneEndpoint::write(const void* sample) noexcept {
  if (writer_ <= 0) return false;
  if (monitor_.deadline_ns > 0) monitor_.note(0, 0, mono_ns());
  type_->to_cyclone(sample, c_sample_.get());
  if (local_) local_->deliver(c_sample_.get(), local_id_);
  // Volatile: with no reader in another process there is nobody to write to.
  if (local_ && remote_readers_.load(std::memory_order_relaxed) == 0) return true;
  return dds_write(writer_, c_sample_.get()) == DDS_RETCODE_OK;
}

bool CycloneEndpoint::wait_for_acks(std::chrono::nanoseconds timeout) {
  return writer_ > 0 && dds_wait_for_acks(writer_, timeout.count()) == DDS_RETCODE_OK;
}

bool CycloneEndpoint::take(void* sample, std::uint64_t* writer) noexcept {
  if (reader_ <= 0) return false;
  // Each flag is cleared before asking, so a sample that arrives meanwhile sets it again. Apart,
  // so a loop topic's reader asks DDS only when DDS delivered (a remote writer's sample): an
  // empty dds_take after each local sample cost ~1 µs of a 10 kHz composed cycle.
  std::uint64_t local_writer = 0;
  if (local_queue_ && maybe_local_.exchange(false) &&
      local_queue_->pop(c_sample_.get(), local_writer)) {
    // One instance per writer on the loop topics: the writer stands for its instance.
    if (monitor_.active()) monitor_.note(local_writer, local_writer, mono_ns());
    type_->from_cyclone(c_sample_.get(), sample);
    if (writer) *writer = local_writer;
    maybe_local_.store(true);  // there may be more
    return true;
  }
  if (!maybe_data_.exchange(false)) return false;
  void* buffers[1] = {c_sample_.get()};
  dds_sample_info_t info;
  while (dds_take(reader_, buffers, &info, 1, 1) > 0) {
    if (!info.valid_data) continue;  // dispose/unregister notifications
    if (monitor_.active()) monitor_.note(info.instance_handle, info.publication_handle, mono_ns());
    type_->from_cyclone(c_sample_.get(), sample);
    if (writer) *writer = info.publication_handle;  // a nonzero handle per matched writer
    maybe_data_.store(true);                        // there may be more
    return true;
  }
  return false;
}

void CycloneEndpoint::poll_events(std::vector<EndpointEvent>& out, std::int64_t now_ns) {
  report_monitor(out, monitor_, nullptr, now_ns);
  // Local readers come and go without a DDS status change of the writer.
  const bool local_change = local_ && writer_ > 0 && local_->readers() != local_readers_seen_;
  if (!status_changed_.exchange(false) && !local_change) return;
  if (writer_ > 0) {
    if (local_) local_readers_seen_ = local_->readers();
    if (monitor_.deadline_ns == 0) {
      dds_offered_deadline_missed_status_t d{};
      dds_get_offered_deadline_missed_status(writer_, &d);
      report(out, Kind::kDeadlineMissed, static_cast<int>(d.total_count), deadline_);
    }
    dds_liveliness_lost_status_t l{};
    dds_get_liveliness_lost_status(writer_, &l);
    report(out, Kind::kLivelinessLost, static_cast<int>(l.total_count), liveliness_);
    dds_offered_incompatible_qos_status_t q{};
    dds_get_offered_incompatible_qos_status(writer_, &q);
    report(out, Kind::kIncompatibleQos, static_cast<int>(q.total_count), incompatible_,
           policy_name(q.last_policy_id));
    dds_publication_matched_status_t m{};
    dds_get_publication_matched_status(writer_, &m);
    report_matched(out, static_cast<int>(m.current_count) + local_readers_seen_);
  } else {
    if (monitor_.deadline_ns == 0) {
      dds_requested_deadline_missed_status_t d{};
      dds_get_requested_deadline_missed_status(reader_, &d);
      report(out, Kind::kDeadlineMissed, static_cast<int>(d.total_count), deadline_);
    }
    if (monitor_.lease_ns == 0) {
      dds_liveliness_changed_status_t l{};
      dds_get_liveliness_changed_status(reader_, &l);
      report_alive(out, static_cast<int>(l.alive_count), static_cast<int>(l.not_alive_count));
    }
    dds_requested_incompatible_qos_status_t q{};
    dds_get_requested_incompatible_qos_status(reader_, &q);
    report(out, Kind::kIncompatibleQos, static_cast<int>(q.total_count), incompatible_,
           policy_name(q.last_policy_id));
    dds_sample_lost_status_t sl{};
    dds_get_sample_lost_status(reader_, &sl);
    report(out, Kind::kSampleLost, static_cast<int>(sl.total_count), lost_);
    dds_subscription_matched_status_t m{};
    dds_get_subscription_matched_status(reader_, &m);
    report_matched(out, static_cast<int>(m.current_count) + local_writers_.load());
  }
}

}  // namespace

std::unique_ptr<Participant::Impl> make_cyclone_participant(const ParticipantConfig& config) {
  return std::make_unique<CycloneParticipant>(config);
}

}  // namespace pkm::runtime::detail

// --- Discovery (discovery.h): the built-in topics ---------------------------------------------
namespace pkm::runtime::detail {
namespace {

DiscoveredEndpoint endpoint_of(const dds_builtintopic_endpoint_t& e, bool writer) {
  DiscoveredEndpoint d;
  d.participant_guid = hex(e.participant_key.v, 12);
  d.writer = writer;
  d.topic = e.topic_name ? e.topic_name : "";
  d.type = e.type_name ? e.type_name : "";
  dds_reliability_kind_t rel;
  dds_duration_t blocking;
  if (dds_qget_reliability(e.qos, &rel, &blocking))
    d.reliability = rel == DDS_RELIABILITY_RELIABLE ? "reliable" : "best-effort";
  dds_durability_kind_t dur;
  if (dds_qget_durability(e.qos, &dur))
    d.durability = dur == DDS_DURABILITY_VOLATILE          ? "volatile"
                   : dur == DDS_DURABILITY_TRANSIENT_LOCAL ? "transient-local"
                   : dur == DDS_DURABILITY_TRANSIENT       ? "transient"
                                                           : "persistent";
  dds_duration_t deadline;
  if (dds_qget_deadline(e.qos, &deadline) && deadline != DDS_INFINITY)
    d.deadline_s = static_cast<double>(deadline) * 1e-9;
  dds_liveliness_kind_t live;
  dds_duration_t lease;
  if (dds_qget_liveliness(e.qos, &live, &lease) && lease != DDS_INFINITY)
    d.liveliness_lease_s = static_cast<double>(lease) * 1e-9;
  return d;
}

struct CycloneDiscovery final : DiscoveryImpl {
  int domain_id = 0;
  dds_entity_t participant = 0, participants_reader = 0, publications = 0, subscriptions = 0;

  explicit CycloneDiscovery(const ParticipantConfig& config) : domain_id(config.domain_id) {
    const std::string who = "node " + config.node_name + ": ";
    participant = create_participant(config, who);
    dds_guid_t own;
    if (dds_get_guid(participant, &own) == DDS_RETCODE_OK) own_guid = hex(own.v, 12);
    participants_reader =
        dds_create_reader(participant, DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, nullptr, nullptr);
    publications =
        dds_create_reader(participant, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
    subscriptions =
        dds_create_reader(participant, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr);
  }
  ~CycloneDiscovery() override {
    dds_delete(participant);
    Domains::instance().release(domain_id);
  }

  void poll() override {
    std::lock_guard<std::mutex> l(m);
    void* samples[64] = {};
    dds_sample_info_t infos[64];
    int n;
    while ((n = dds_take(participants_reader, samples, infos, 64, 64)) > 0) {
      for (int i = 0; i < n; ++i) {
        const auto* p = static_cast<const dds_builtintopic_participant_t*>(samples[i]);
        const std::string guid = hex(p->key.v, 12);
        if (infos[i].instance_state != DDS_IST_ALIVE) {
          participants.erase(guid);
          continue;
        }
        if (!infos[i].valid_data) continue;
        DiscoveredParticipant d;
        d.guid = guid;
        d.vendor = vendor_name(p->key.v[0], p->key.v[1]);
        char* name = nullptr;
        if (dds_qget_entity_name(p->qos, &name) && name) d.name = name;
        dds_free(name);
        void* data = nullptr;
        size_t size = 0;
        if (dds_qget_userdata(p->qos, &data, &size) && data)
          d.user_data.assign(static_cast<const char*>(data), size);
        dds_free(data);
        participants[guid] = d;
      }
      dds_return_loan(participants_reader, samples, n);
    }
    take_endpoints(publications, writers, true);
    take_endpoints(subscriptions, readers, false);
  }
  void take_endpoints(dds_entity_t reader, std::map<std::string, DiscoveredEndpoint>& into,
                      bool writer) {
    void* samples[64] = {};
    dds_sample_info_t infos[64];
    int n;
    while ((n = dds_take(reader, samples, infos, 64, 64)) > 0) {
      for (int i = 0; i < n; ++i) {
        const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
        const std::string guid = hex(e->key.v, 16);
        if (infos[i].instance_state != DDS_IST_ALIVE)
          into.erase(guid);
        else if (infos[i].valid_data)
          into[guid] = endpoint_of(*e, writer);
      }
      dds_return_loan(reader, samples, n);
    }
  }
};

}  // namespace

std::unique_ptr<DiscoveryImpl> make_cyclone_discovery(const ParticipantConfig& config) {
  return std::make_unique<CycloneDiscovery>(config);
}

}  // namespace pkm::runtime::detail
