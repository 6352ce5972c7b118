// latency_probe: round trip of one DDS hop pair (ping JointState best-effort → pong Command
// reliable, the cell's state/command QoS) between two processes on the loopback profile, by
// wake-up variant, next to Cyclone ddsperf in the same run. A benchmark, not a test.
//
//   latency_probe suite [--rounds R] [--count N] [--rate HZ] [--variants V,V,...]
//                       [--old BIN [--old-profile XML]]
//   latency_probe ping  --variant V --domain D [--count N] [--rate HZ]   (prints one result line)
//   latency_probe pong  --variant V --domain D
//
// A variant is a mechanism plus options joined by '+':
//   runtime   pkm::runtime Writer/Reader/NodeLoop exactly as the nodes use them: wait(), take()
//             until empty, drain_events() every iteration (QoS from the table, period 1 ms:
//             DEADLINE 2 ms, liveliness lease 50 ms). Option "nopoll": no drain_events().
//   waitset   raw Fast DDS: WaitSet on the reader's StatusCondition (data_available only).
//   cv        raw Fast DDS: DataReaderListener::on_data_available wakes the main thread (futex).
//   pre       raw Fast DDS: on_data_available takes the sample into a buffer and wakes the main
//             thread, which reads the buffer (no DDS lock taken by the main thread).
//   inline    raw Fast DDS: the reply is written inside on_data_available (no thread hand-off).
//   ddsperf   Cyclone ddsperf ping/pong (loopback-only config), the floor.
//   cyclone   Cyclone DDS (C API) with our own state/command types (idlc), as ddsperf's config:
//             what a Cyclone backend of the runtime would cost (built when CycloneDDS is found).
//   cyclone_listener  the same, pong answering in Cyclone's receive thread (as ddsperf does).
// Options: be (raw: command best-effort too), npa (raw: reliable without positive ACKs), nopig
// (raw: no heartbeat piggy-backed on data), ds (raw: Fast DDS data sharing on), dl (raw: DEADLINE 2
// ms), lv (raw: automatic liveliness, lease 50 ms), poll (raw: every get_*_status of both endpoints
// each iteration, as poll_events() did), shm (profile pkm_loopback_shm, UDP + shared memory,
// instead of the default UDP-only pkm_loopback), rt (SCHED_FIFO 80 for every thread of both
// processes), pin (ping on CPU 0, pong on CPU 1), pin1 (both on CPU 1). "old:" before a variant
// runs it with the binary given by --old (a probe built against the previous runtime) and, with
// --old-profile, PKM_DDS_PROFILE=XML (that runtime's profile file).
#include <fcntl.h>
#include <linux/futex.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#ifdef PKM_PROBE_CYCLONE
#include <dds/dds.h>

#include "pkm_msgs.h"  // idlc: C types of idl/pkm_msgs.idl (pkm_msgs_c)
#endif
#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <pkm/msg/pkm_msgs.h>
#include <pkm/msg/pkm_msgsPubSubTypes.h>

#include "pkm/runtime/node_loop.h"
#include "pkm/runtime/realtime.h"

#ifndef PKM_DEFAULT_DDS_PROFILE
#define PKM_DEFAULT_DDS_PROFILE "deploy/dds/fastdds_loopback.xml"
#endif

namespace fdds = eprosima::fastdds::dds;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

namespace {

constexpr std::uint64_t kStop = ~std::uint64_t{0};

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

struct Variant {
  std::string mech;  // runtime | waitset | cv | inline | ddsperf
  bool dl = false, lv = false, poll = false, shm = false, rt = false, nopoll = false;
  bool be = false, npa = false, nopig = false, ds = false;
  int pin = 0;  // 0: none, 1: ping CPU0 / pong CPU1, 2: both on CPU 1
  std::string profile() const { return shm ? "pkm_loopback_shm" : "pkm_loopback"; }
};

Variant parse_variant(const std::string& text) {
  Variant v;
  std::stringstream ss(text);
  std::string tok;
  bool first = true;
  while (std::getline(ss, tok, '+')) {
    if (first) {
      v.mech = tok;
      first = false;
      continue;
    }
    static const std::pair<const char*, bool Variant::*> kFlags[] = {
        {"dl", &Variant::dl},   {"lv", &Variant::lv},   {"poll", &Variant::poll},
        {"shm", &Variant::shm}, {"rt", &Variant::rt},   {"nopoll", &Variant::nopoll},
        {"be", &Variant::be},   {"npa", &Variant::npa}, {"nopig", &Variant::nopig},
        {"ds", &Variant::ds}};
    const auto flag = std::find_if(std::begin(kFlags), std::end(kFlags),
                                   [&](const auto& f) { return tok == f.first; });
    if (flag != std::end(kFlags))
      v.*(flag->second) = true;
    else if (tok == "pin")
      v.pin = 1;
    else if (tok == "pin1")
      v.pin = 2;
    else {
      std::fprintf(stderr, "latency_probe: unknown option '%s' in variant '%s'\n", tok.c_str(),
                   text.c_str());
      std::exit(2);
    }
  }
  return v;
}

void apply_scheduling(const Variant& v, bool ping) {
  const int cpu = v.pin == 1 ? (ping ? 0 : 1) : v.pin == 2 ? 1 : -1;
  if (!v.rt && cpu < 0) return;
  const std::string err = pkm::runtime::apply_realtime_scheduling(v.rt ? 80 : 0, cpu);
  if (!err.empty()) std::fprintf(stderr, "latency_probe: %s\n", err.c_str());
}

// ---- a futex-based wake-up, as a listener would signal the node thread ----------------------
struct Wake {
  std::atomic<std::uint32_t> word{0};
  void notify() {
    if (word.exchange(1) == 0)
      syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), FUTEX_WAKE_PRIVATE, 1, nullptr,
              nullptr, 0);
  }
  void wait(std::chrono::nanoseconds timeout) {
    if (word.exchange(0) != 0) return;
    timespec ts{static_cast<time_t>(timeout.count() / 1000000000),
                static_cast<long>(timeout.count() % 1000000000)};
    syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), FUTEX_WAIT_PRIVATE, 0, &ts, nullptr,
            0);
    word.store(0);
  }
};

// ---- one side's endpoints, behind the mechanism ------------------------------------------------
class Side {
 public:
  virtual ~Side() = default;
  virtual bool matched() = 0;
  /// ping: JointState seq; pong: Command seq.
  virtual bool send(std::uint64_t seq) = 0;
  /// Waits until a sample arrives or `timeout`; appends the seqs taken (and, for inline, the
  /// receive stamps).
  virtual void wait_take(std::chrono::nanoseconds timeout, std::vector<std::uint64_t>& seqs,
                         std::vector<std::int64_t>& stamps) = 0;
};

// Through our runtime, exactly as the cell's nodes do it.
class RuntimeSide final : public Side {
 public:
  RuntimeSide(const Variant& v, int domain, bool ping)
      : v_(v),
        ping_(ping),
        participant_({ping ? "ping" : "pong", "", v.profile(), domain, "probe/", 1e-3}) {
    if (ping) {
      state_w_ = std::make_unique<pkm::runtime::Writer<pkm::msg::JointState>>(
          participant_, "state", pkm::runtime::TopicKind::kState);
      command_r_ = std::make_unique<pkm::runtime::Reader<pkm::msg::Command>>(
          participant_, "command", pkm::runtime::TopicKind::kCommand);
      loop_.watch(*state_w_);
      loop_.watch(*command_r_);
    } else {
      state_r_ = std::make_unique<pkm::runtime::Reader<pkm::msg::JointState>>(
          participant_, "state", pkm::runtime::TopicKind::kState);
      command_w_ = std::make_unique<pkm::runtime::Writer<pkm::msg::Command>>(
          participant_, "command", pkm::runtime::TopicKind::kCommand);
      loop_.watch(*state_r_);
      loop_.watch(*command_w_);
    }
  }
  bool matched() override {
    (void)loop_.drain_events();
    return ping_ ? state_w_->core().matched() > 0 && command_r_->core().matched() > 0
                 : state_r_->core().matched() > 0 && command_w_->core().matched() > 0;
  }
  bool send(std::uint64_t seq) override {
    if (ping_) {
      st_.seq(seq);
      st_.stamp_ns(now_ns());
      return state_w_->write(st_);
    }
    cmd_.seq(seq);
    return command_w_->write(cmd_);
  }
  void wait_take(std::chrono::nanoseconds timeout, std::vector<std::uint64_t>& seqs,
                 std::vector<std::int64_t>& stamps) override {
    loop_.wait(timeout);
    if (ping_) {
      while (command_r_->take(cmd_in_)) {
        seqs.push_back(cmd_in_.seq());
        stamps.push_back(now_ns());
      }
    } else {
      while (state_r_->take(st_in_)) {
        seqs.push_back(st_in_.seq());
        stamps.push_back(now_ns());
      }
    }
    if (!v_.nopoll) (void)loop_.drain_events();
  }

 private:
  Variant v_;
  bool ping_;
  pkm::runtime::NodeLoop loop_;
  pkm::runtime::Participant participant_;
  std::unique_ptr<pkm::runtime::Writer<pkm::msg::JointState>> state_w_;
  std::unique_ptr<pkm::runtime::Reader<pkm::msg::JointState>> state_r_;
  std::unique_ptr<pkm::runtime::Writer<pkm::msg::Command>> command_w_;
  std::unique_ptr<pkm::runtime::Reader<pkm::msg::Command>> command_r_;
  pkm::msg::JointState st_, st_in_;
  pkm::msg::Command cmd_, cmd_in_;
};

// Raw Fast DDS with the runtime's QoS (endpoint.cc apply()), the mechanism varied.
class RawSide final : public Side, public fdds::DataReaderListener {
 public:
  RawSide(const Variant& v, int domain, bool ping) : v_(v), ping_(ping) {
    auto* f = fdds::DomainParticipantFactory::get_instance();
    const char* env = std::getenv("PKM_DDS_PROFILE");
    if (f->load_XML_profiles_file(env && *env ? env : PKM_DEFAULT_DDS_PROFILE) !=
        ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("cannot load the profile file");
    participant_ = f->create_participant_with_profile(domain, v.profile());
    if (!participant_) throw std::runtime_error("cannot create the participant");
    pub_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    sub_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    fdds::TypeSupport st(new pkm::msg::JointStatePubSubType());
    fdds::TypeSupport cm(new pkm::msg::CommandPubSubType());
    st.register_type(participant_);
    cm.register_type(participant_);
    auto* state_t =
        participant_->create_topic("probe/state", st.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    auto* command_t =
        participant_->create_topic("probe/command", cm.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::Topic* out = ping ? state_t : command_t;
    fdds::Topic* in = ping ? command_t : state_t;
    // state best-effort, command reliable (unless "be")
    const bool out_reliable = !ping && !v.be, in_reliable = ping && !v.be;
    fdds::DataWriterQos wq = pub_->get_default_datawriter_qos();
    qos(wq, out_reliable);
    writer_ = pub_->create_datawriter(out, wq, nullptr, fdds::StatusMask::none());
    fdds::DataReaderQos rq = sub_->get_default_datareader_qos();
    qos(rq, in_reliable);
    const bool listen = v.mech == "cv" || v.mech == "inline" || v.mech == "pre";
    reader_ = sub_->create_datareader(
        in, rq, listen ? this : nullptr,
        listen ? fdds::StatusMask::data_available() : fdds::StatusMask::none());
    if (!writer_ || !reader_) throw std::runtime_error("cannot create the endpoints");
    if (v.mech == "waitset") {
      reader_->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
      waitset_.attach_condition(reader_->get_statuscondition());
    }
  }
  ~RawSide() override {
    reader_->set_listener(nullptr);
    if (v_.mech == "waitset") waitset_.detach_condition(reader_->get_statuscondition());
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  bool matched() override {
    fdds::PublicationMatchedStatus pm;
    fdds::SubscriptionMatchedStatus sm;
    writer_->get_publication_matched_status(pm);
    reader_->get_subscription_matched_status(sm);
    return pm.current_count > 0 && sm.current_count > 0;
  }
  bool send(std::uint64_t seq) override {
    if (ping_) {
      st_.seq(seq);
      st_.stamp_ns(now_ns());
      return writer_->write(&st_);
    }
    cmd_.seq(seq);
    return writer_->write(&cmd_);
  }
  void wait_take(std::chrono::nanoseconds timeout, std::vector<std::uint64_t>& seqs,
                 std::vector<std::int64_t>& stamps) override {
    if (v_.mech == "waitset") {
      fdds::ConditionSeq active;
      const auto s = std::chrono::duration_cast<std::chrono::seconds>(timeout);
      waitset_.wait(active,
                    eprosima::fastrtps::Duration_t(static_cast<int32_t>(s.count()),
                                                   static_cast<uint32_t>((timeout - s).count())));
    } else if (v_.mech == "cv") {
      wake_.wait(timeout);
    } else if (v_.mech == "pre") {  // the callback took the samples: no DDS lock here
      wake_.wait(timeout);
      std::lock_guard<std::mutex> lock(inline_mutex_);
      for (std::size_t j = 0; j < inline_seqs_.size(); ++j) {
        seqs.push_back(inline_seqs_[j]);
        stamps.push_back(now_ns());
      }
      inline_seqs_.clear();
      inline_stamps_.clear();
      if (v_.poll) poll();
      return;
    } else {  // inline: the callback did the work
      wake_.wait(timeout);
      std::lock_guard<std::mutex> lock(inline_mutex_);
      seqs.insert(seqs.end(), inline_seqs_.begin(), inline_seqs_.end());
      stamps.insert(stamps.end(), inline_stamps_.begin(), inline_stamps_.end());
      inline_seqs_.clear();
      inline_stamps_.clear();
      return;
    }
    std::uint64_t seq;
    while (take(seq)) {
      seqs.push_back(seq);
      stamps.push_back(now_ns());
    }
    if (v_.poll) poll();
  }

  void on_data_available(fdds::DataReader*) override {
    if (v_.mech == "cv") {
      wake_.notify();
      return;
    }
    std::uint64_t seq;
    while (take(seq)) {
      const auto t = now_ns();
      if (!ping_ && seq != kStop && v_.mech == "inline")
        send(seq);  // answer from the receive thread
      std::lock_guard<std::mutex> lock(inline_mutex_);
      inline_seqs_.push_back(seq);
      inline_stamps_.push_back(t);
    }
    wake_.notify();
  }

 private:
  template <class Q>
  void qos(Q& q, bool reliable) const {
    q.reliability().kind =
        reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
    q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
    q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = 1;
    if (v_.ds)
      q.data_sharing().automatic();
    else
      q.data_sharing().off();
    if constexpr (std::is_same_v<Q, fdds::DataWriterQos>) {
      if (v_.npa) q.reliable_writer_qos().disable_positive_acks.enabled = true;
      if (v_.nopig) q.reliable_writer_qos().disable_heartbeat_piggyback = true;
    } else {
      if (v_.npa) q.reliable_reader_qos().disable_positive_ACKs.enabled = true;
    }
    q.resource_limits().max_instances = 16;
    q.resource_limits().max_samples = 16;
    q.resource_limits().max_samples_per_instance = 1;
    q.resource_limits().allocated_samples = 1;
    if (v_.dl) q.deadline().period = eprosima::fastrtps::Duration_t(2e-3);
    if (v_.lv) {
      q.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
      q.liveliness().lease_duration = eprosima::fastrtps::Duration_t(0.05);
      q.liveliness().announcement_period = eprosima::fastrtps::Duration_t(0.05 / 3);
    }
  }
  bool take(std::uint64_t& seq) {
    fdds::SampleInfo info;
    if (ping_) {
      while (reader_->take_next_sample(&cmd_in_, &info) == ReturnCode_t::RETCODE_OK)
        if (info.valid_data) {
          seq = cmd_in_.seq();
          return true;
        }
    } else {
      while (reader_->take_next_sample(&st_in_, &info) == ReturnCode_t::RETCODE_OK)
        if (info.valid_data) {
          seq = st_in_.seq();
          return true;
        }
    }
    return false;
  }
  void poll() {  // what EndpointCore::poll_events() did for one writer and one reader
    fdds::OfferedDeadlineMissedStatus a;
    writer_->get_offered_deadline_missed_status(a);
    fdds::LivelinessLostStatus b;
    writer_->get_liveliness_lost_status(b);
    fdds::OfferedIncompatibleQosStatus c;
    writer_->get_offered_incompatible_qos_status(c);
    fdds::PublicationMatchedStatus d;
    writer_->get_publication_matched_status(d);
    fdds::RequestedDeadlineMissedStatus e;
    reader_->get_requested_deadline_missed_status(e);
    fdds::LivelinessChangedStatus f;
    reader_->get_liveliness_changed_status(f);
    fdds::RequestedIncompatibleQosStatus g;
    reader_->get_requested_incompatible_qos_status(g);
    fdds::SampleLostStatus h;
    reader_->get_sample_lost_status(h);
    fdds::SubscriptionMatchedStatus i;
    reader_->get_subscription_matched_status(i);
  }

  Variant v_;
  bool ping_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* pub_ = nullptr;
  fdds::Subscriber* sub_ = nullptr;
  fdds::DataWriter* writer_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
  fdds::WaitSet waitset_;
  Wake wake_;
  std::mutex inline_mutex_;
  std::vector<std::uint64_t> inline_seqs_;
  std::vector<std::int64_t> inline_stamps_;
  pkm::msg::JointState st_, st_in_;
  pkm::msg::Command cmd_, cmd_in_;
};

#ifdef PKM_PROBE_CYCLONE
// The same exchange with Cyclone DDS 0.10 (C API) and idlc's C types of our own IDL, on the
// loopback-only configuration ddsperf uses here; QoS as our table (best effort, keep last 1):
// what a Cyclone backend of nodes/runtime would cost, before writing one.
class CycloneSide final : public Side {
 public:
  // `in_listener`: pong answers in Cyclone's receive thread (the data-available listener), as
  // ddsperf does; ping's listener stamps and hands over. Else a waitset in the main thread.
  CycloneSide(int domain, bool ping, bool in_listener) : ping_(ping), in_listener_(in_listener) {
    setenv("CYCLONEDDS_URI",
           "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface "
           "address=\"127.0.0.1\"/></Interfaces><AllowMulticast>false</AllowMulticast></General>"
           "<Discovery><Peers><Peer Address=\"127.0.0.1\"/></Peers><ParticipantIndex>auto"
           "</ParticipantIndex><MaxAutoParticipantIndex>20</MaxAutoParticipantIndex></Discovery>"
           "</Domain></CycloneDDS>",
           1);
    participant_ = dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr);
    if (participant_ < 0) throw std::runtime_error("dds_create_participant failed");
    dds_qos_t* qos = dds_create_qos();
    dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
    const dds_entity_t state =
        dds_create_topic(participant_, &pkm_msg_JointState_desc, "probe_state", qos, nullptr);
    const dds_entity_t command =
        dds_create_topic(participant_, &pkm_msg_Command_desc, "probe_command", qos, nullptr);
    writer_ = dds_create_writer(participant_, ping ? state : command, qos, nullptr);
    dds_listener_t* listener = nullptr;
    if (in_listener) {
      listener = dds_create_listener(this);
      dds_lset_data_available(listener, [](dds_entity_t reader, void* self) {
        static_cast<CycloneSide*>(self)->on_data(reader);
      });
    }
    reader_ = dds_create_reader(participant_, ping ? command : state, qos, listener);
    if (listener) dds_delete_listener(listener);
    dds_delete_qos(qos);
    if (writer_ < 0 || reader_ < 0) throw std::runtime_error("Cyclone endpoints failed");
    waitset_ = dds_create_waitset(participant_);
    const dds_entity_t readable = dds_create_readcondition(reader_, DDS_ANY_STATE);
    dds_waitset_attach(waitset_, readable, reader_);
  }
  ~CycloneSide() override { dds_delete(participant_); }
  bool matched() override {
    dds_publication_matched_status_t pub{};
    dds_subscription_matched_status_t sub{};
    dds_get_publication_matched_status(writer_, &pub);
    dds_get_subscription_matched_status(reader_, &sub);
    return pub.current_count > 0 && sub.current_count > 0;
  }
  bool send(std::uint64_t seq) override {
    if (ping_) {
      state_.seq = seq;
      state_.stamp_ns = now_ns();
      state_.actuator_count = 3;
      return dds_write(writer_, &state_) == DDS_RETCODE_OK;
    }
    command_.seq = seq;
    command_.supervisor_stamp_ns = now_ns();
    command_.actuator_count = 3;
    return dds_write(writer_, &command_) == DDS_RETCODE_OK;
  }
  void wait_take(std::chrono::nanoseconds timeout, std::vector<std::uint64_t>& seqs,
                 std::vector<std::int64_t>& stamps) override {
    if (in_listener_) {
      wake_.wait(timeout);
      std::lock_guard<std::mutex> lock(mutex_);
      seqs.insert(seqs.end(), taken_.begin(), taken_.end());
      stamps.insert(stamps.end(), taken_stamps_.begin(), taken_stamps_.end());
      taken_.clear();
      taken_stamps_.clear();
      return;
    }
    dds_attach_t triggered;
    dds_waitset_wait(waitset_, &triggered, 1, std::max<dds_duration_t>(0, timeout.count()));
    void* sample = ping_ ? static_cast<void*>(&command_in_) : static_cast<void*>(&state_in_);
    dds_sample_info_t info;
    while (dds_take(reader_, &sample, &info, 1, 1) > 0) {
      if (!info.valid_data) continue;
      seqs.push_back(ping_ ? command_in_.seq : state_in_.seq);
      stamps.push_back(now_ns());
    }
  }

 private:
  void on_data(dds_entity_t reader) {
    pkm_msg_JointState st{};
    pkm_msg_Command cmd{};
    void* sample = ping_ ? static_cast<void*>(&cmd) : static_cast<void*>(&st);
    dds_sample_info_t info;
    while (dds_take(reader, &sample, &info, 1, 1) > 0) {
      if (!info.valid_data) continue;
      const std::uint64_t seq = ping_ ? cmd.seq : st.seq;
      const std::int64_t stamp = now_ns();
      if (!ping_ && seq != kStop) send(seq);  // answered here, in the receive thread
      {
        std::lock_guard<std::mutex> lock(mutex_);
        taken_.push_back(seq);
        taken_stamps_.push_back(stamp);
      }
      wake_.notify();
    }
  }

  bool ping_, in_listener_;
  Wake wake_;
  std::mutex mutex_;
  std::vector<std::uint64_t> taken_;
  std::vector<std::int64_t> taken_stamps_;
  dds_entity_t participant_ = 0, writer_ = 0, reader_ = 0, waitset_ = 0;
  pkm_msg_JointState state_{}, state_in_{};
  pkm_msg_Command command_{}, command_in_{};
};
#endif

std::unique_ptr<Side> make_side(const Variant& v, int domain, bool ping) {
  if (v.mech == "runtime") return std::make_unique<RuntimeSide>(v, domain, ping);
#ifdef PKM_PROBE_CYCLONE
  if (v.mech == "cyclone" || v.mech == "cyclone_listener")
    return std::make_unique<CycloneSide>(domain, ping, v.mech == "cyclone_listener");
#endif
  if (v.mech == "waitset" || v.mech == "cv" || v.mech == "inline" || v.mech == "pre")
    return std::make_unique<RawSide>(v, domain, ping);
  std::fprintf(stderr, "latency_probe: unknown mechanism '%s'\n", v.mech.c_str());
  std::exit(2);
}

bool wait_matched(Side& side, std::chrono::seconds limit) {
  const auto until = Clock::now() + limit;
  std::vector<std::uint64_t> s;
  std::vector<std::int64_t> t;
  while (Clock::now() < until) {
    if (side.matched()) return true;
    side.wait_take(20ms, s, t);
  }
  return false;
}

struct Stats {
  double median = 0, p90 = 0, p99 = 0, p999 = 0, max = 0;
  std::size_t n = 0;
};
Stats stats(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {
    return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
  };
  s.median = at(0.5);
  s.p90 = at(0.9);
  s.p99 = at(0.99);
  s.p999 = at(0.999);
  s.max = v.back();
  s.n = v.size();
  return s;
}

// Context switches (voluntary + involuntary) and CPU time of the whole process (every thread).
struct Usage {
  double cs = 0, cpu_us = 0;
};
Usage usage_now() {
  rusage r{};
  getrusage(RUSAGE_SELF, &r);
  Usage u;
  u.cs = static_cast<double>(r.ru_nvcsw + r.ru_nivcsw);
  u.cpu_us = 1e6 * static_cast<double>(r.ru_utime.tv_sec + r.ru_stime.tv_sec) +
             static_cast<double>(r.ru_utime.tv_usec + r.ru_stime.tv_usec);
  return u;
}
int warmup_of(int count) {
  return std::max(50, count / 20);
}

volatile sig_atomic_t g_stop = 0;

int run_pong(const Variant& v, int domain, int count) {
  signal(SIGTERM, [](int) { g_stop = 1; });
  apply_scheduling(v, false);
  auto side = make_side(v, domain, false);
  std::vector<std::uint64_t> seqs;
  std::vector<std::int64_t> stamps;
  auto idle_until = Clock::now() + 60s;
  const auto warmup = static_cast<std::uint64_t>(warmup_of(count));
  Usage start{};
  long long replies = -1;
  while (!g_stop && Clock::now() < idle_until) {
    seqs.clear();
    stamps.clear();
    side->wait_take(100ms, seqs, stamps);
    for (auto s : seqs) {
      if (s == kStop) {
        const Usage end = usage_now();
        if (replies > 0)
          std::printf("USAGE cs %.2f cpu %.1f\n",
                      (end.cs - start.cs) / static_cast<double>(replies),
                      (end.cpu_us - start.cpu_us) / static_cast<double>(replies));
        std::fflush(stdout);
        return 0;
      }
      if (s == warmup && replies < 0) {
        start = usage_now();
        replies = 0;
      }
      if (replies >= 0) ++replies;
      // (pre: taken by the listener, answered here; inline, cyclone_listener: answered there)
      if (v.mech != "inline" && v.mech != "cyclone_listener") side->send(s);
      idle_until = Clock::now() + 20s;
    }
  }
  return 0;
}

int run_ping(const Variant& v, int domain, int count, double rate) {
  apply_scheduling(v, true);
  auto side = make_side(v, domain, true);
  if (!wait_matched(*side, 20s)) {
    std::printf("RESULT nomatch\n");
    return 3;
  }
  std::this_thread::sleep_for(300ms);  // let discovery traffic settle
  const int warmup = warmup_of(count);
  Usage u0{};
  std::vector<double> rtt;
  rtt.reserve(static_cast<std::size_t>(count));
  std::vector<std::uint64_t> seqs;
  std::vector<std::int64_t> stamps;
  int lost = 0;
  const auto period = rate > 0 ? std::chrono::nanoseconds(static_cast<long long>(1e9 / rate))
                               : std::chrono::nanoseconds(0);
  const auto start = Clock::now();
  auto t_first = Clock::now();
  for (int i = 0; i < warmup + count; ++i) {
    if (i == warmup) {
      t_first = Clock::now();
      u0 = usage_now();
    }
    if (rate > 0) std::this_thread::sleep_until(start + i * period);
    const std::int64_t t0 = now_ns();
    side->send(static_cast<std::uint64_t>(i));
    bool got = false;
    const auto give_up = Clock::now() + 50ms;
    while (!got && Clock::now() < give_up) {
      seqs.clear();
      stamps.clear();
      side->wait_take(give_up - Clock::now(), seqs, stamps);
      for (std::size_t j = 0; j < seqs.size(); ++j)
        if (seqs[j] == static_cast<std::uint64_t>(i)) {
          got = true;
          if (i >= warmup) rtt.push_back(1e-3 * static_cast<double>(stamps[j] - t0));
        }
    }
    if (!got && i >= warmup) ++lost;
  }
  const double secs = std::chrono::duration<double>(Clock::now() - t_first).count();
  const Usage u1 = usage_now();
  for (int i = 0; i < 5; ++i) {  // tell pong to end
    side->send(kStop);
    std::this_thread::sleep_for(5ms);
  }
  const Stats s = stats(rtt);
  std::printf("RESULT median %.1f p90 %.1f p99 %.1f p999 %.1f max %.1f n %zu lost %d rate %.0f\n",
              s.median, s.p90, s.p99, s.p999, s.max, s.n, lost, static_cast<double>(count) / secs);
  std::printf("USAGE cs %.2f cpu %.1f\n", (u1.cs - u0.cs) / count, (u1.cpu_us - u0.cpu_us) / count);
  std::fflush(stdout);
  return 0;
}

// ---- the suite: every variant, interleaved, rounds times -------------------------------------
std::string self_path() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "latency_probe";
}

pid_t spawn(const std::vector<std::string>& args, const std::string& out,
            const std::string& profile = {}) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  if (!profile.empty()) setenv("PKM_DDS_PROFILE", profile.c_str(), 1);
  const int fd = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  dup2(fd, 1);
  dup2(fd, 2);
  std::vector<char*> argv;
  std::vector<std::string> copy = args;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  execvp(argv[0], argv.data());
  _exit(127);
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

struct Result {
  bool ok = false;
  double median = 0, p99 = 0, max = 0, rate = 0;
  int lost = 0;
  double ping_cs = -1, ping_cpu = -1, pong_cs = -1, pong_cpu = -1;  // per round trip
};

void parse_usage(const std::string& out, double& cs, double& cpu) {
  const auto at = out.find("USAGE cs");
  if (at != std::string::npos) std::sscanf(out.c_str() + at, "USAGE cs %lf cpu %lf", &cs, &cpu);
}

Result parse_result(const std::string& out) {
  Result r;
  const auto at = out.find("RESULT median");
  if (at == std::string::npos) return r;
  double p90, p999;
  std::size_t n;
  r.ok = std::sscanf(out.c_str() + at,
                     "RESULT median %lf p90 %lf p99 %lf p999 %lf max %lf n %zu lost %d rate %lf",
                     &r.median, &p90, &r.p99, &p999, &r.max, &n, &r.lost, &r.rate) == 8;
  return r;
}

// Cyclone ddsperf with a loopback-only configuration (as bench/cell_latency.sh).
Result run_ddsperf(const Variant& v, int domain, int count, double rate, const std::string& dir) {
  const std::string cfg = dir + "/cyclone.xml";
  {
    std::ofstream f(cfg);
    f << "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface "
         "address=\"127.0.0.1\"/></Interfaces><AllowMulticast>false</AllowMulticast></General>"
         "<Discovery><Peers><Peer Address=\"127.0.0.1\"/></Peers><ParticipantIndex>auto</"
         "ParticipantIndex><MaxAutoParticipantIndex>20</MaxAutoParticipantIndex></Discovery>"
         "</Domain></CycloneDDS>";
  }
  setenv("CYCLONEDDS_URI", ("file://" + cfg).c_str(), 1);
  const int secs = std::max(2, static_cast<int>(count / std::max(rate, 1000.0)) + 1);
  auto wrap = [&](bool ping, std::vector<std::string> args) {
    std::vector<std::string> a;
    const int cpu = v.pin == 1 ? (ping ? 0 : 1) : v.pin == 2 ? 1 : -1;
    if (cpu >= 0) a.insert(a.end(), {"taskset", "-c", std::to_string(cpu)});
    if (v.rt) a.insert(a.end(), {"chrt", "-f", "80"});
    a.insert(a.end(), args.begin(), args.end());
    return a;
  };
  const pid_t pong = spawn(wrap(false, {"ddsperf", "-i", std::to_string(domain), "-D",
                                        std::to_string(secs + 3), "pong"}),
                           dir + "/ddsperf_pong.txt");
  std::this_thread::sleep_for(1s);
  std::vector<std::string> ping_args = {
      "ddsperf", "-i", std::to_string(domain), "-D", std::to_string(secs + 1), "ping"};
  if (rate > 0) ping_args.push_back(std::to_string(static_cast<int>(rate)) + "Hz");
  const pid_t ping = spawn(wrap(true, ping_args), dir + "/ddsperf_ping.txt");
  int status = 0;
  waitpid(ping, &status, 0);
  kill(pong, SIGTERM);
  waitpid(pong, &status, 0);
  unsetenv("CYCLONEDDS_URI");
  // Per-second lines: "... mean Xus min Xus 50% Xus 90% Xus 99% Xus max Xus cnt N": the median
  // of the per-second medians (and the worst 99 %), skipping the first second.
  std::ifstream f(dir + "/ddsperf_ping.txt");
  std::string line;
  std::vector<double> med, p99, mx, cnt;
  while (std::getline(f, line)) {
    double m50, m99, mmax, c;
    const auto a = line.find(" 50% "), b = line.find(" 99% "), d = line.find(" max "),
               e = line.find(" cnt ");
    if (a == std::string::npos || b == std::string::npos || d == std::string::npos) continue;
    if (std::sscanf(line.c_str() + a, " 50%% %lfus", &m50) == 1 &&
        std::sscanf(line.c_str() + b, " 99%% %lfus", &m99) == 1 &&
        std::sscanf(line.c_str() + d, " max %lfus", &mmax) == 1) {
      med.push_back(m50);
      p99.push_back(m99);
      mx.push_back(mmax);
      cnt.push_back(
          e != std::string::npos && std::sscanf(line.c_str() + e, " cnt %lf", &c) == 1 ? c : 0);
    }
  }
  Result r;
  if (med.size() > 1) {
    med.erase(med.begin());
    p99.erase(p99.begin());
    mx.erase(mx.begin());
    cnt.erase(cnt.begin());
    r.ok = true;
    r.median = stats(med).median;
    r.p99 = stats(p99).median;
    r.max = *std::max_element(mx.begin(), mx.end());
    r.rate = stats(cnt).median;
  }
  return r;
}

int run_suite(int rounds, int count, double rate, const std::vector<std::string>& variants,
              const std::string& old_bin, const std::string& old_profile) {
  const std::string self = self_path();
  char tmpl[] = "/tmp/latency_probe.XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  std::map<std::string, std::vector<Result>> results;
  int domain = 150 + static_cast<int>(getpid() % 40);
  std::printf("latency_probe suite: %d rounds × %zu variants, %d round trips each at %s\n", rounds,
              variants.size(), count,
              rate > 0 ? (std::to_string(static_cast<int>(rate)) + " Hz").c_str() : "full speed");
  std::fflush(stdout);
  for (int r = 0; r < rounds; ++r) {
    for (const auto& name : variants) {
      const bool old = name.rfind("old:", 0) == 0;
      const std::string vname = old ? name.substr(4) : name;
      const Variant v = parse_variant(vname);
      const std::string bin = old ? old_bin : self;
      const std::string profile = old ? old_profile : std::string();
      domain = 150 + (domain - 150 + 1) % 80;
      Result res;
      if (v.mech == "ddsperf") {
        res = run_ddsperf(v, domain, count, rate, dir);
      } else {
        const std::string d = std::to_string(domain);
        const pid_t pong = spawn(
            {bin, "pong", "--variant", vname, "--domain", d, "--count", std::to_string(count)},
            dir + "/pong.txt", profile);
        const pid_t ping = spawn({bin, "ping", "--variant", vname, "--domain", d, "--count",
                                  std::to_string(count), "--rate", std::to_string(rate)},
                                 dir + "/ping.txt", profile);
        int status = 0;
        waitpid(ping, &status, 0);
        const auto until = Clock::now() + 3s;
        while (waitpid(pong, &status, WNOHANG) == 0 && Clock::now() < until)
          std::this_thread::sleep_for(20ms);
        if (kill(pong, SIGTERM) == 0) waitpid(pong, &status, 0);
        res = parse_result(slurp(dir + "/ping.txt"));
        parse_usage(slurp(dir + "/ping.txt"), res.ping_cs, res.ping_cpu);
        parse_usage(slurp(dir + "/pong.txt"), res.pong_cs, res.pong_cpu);
        if (!res.ok)
          std::fprintf(stderr, "%s: %s\n", name.c_str(), slurp(dir + "/ping.txt").c_str());
      }
      results[name].push_back(res);
      std::printf("  round %d  %-28s median %7.1f µs  p99 %7.1f µs  max %8.1f µs  %6.0f rt/s",
                  r + 1, name.c_str(), res.median, res.p99, res.max, res.rate);
      if (res.ping_cs >= 0 && res.pong_cs >= 0)
        std::printf("  %4.1f cs %5.0f µs cpu", res.ping_cs + res.pong_cs,
                    res.ping_cpu + res.pong_cpu);
      std::printf("%s\n", res.ok ? (res.lost ? (" lost " + std::to_string(res.lost)).c_str() : "")
                                 : "  FAILED");
      std::fflush(stdout);
    }
  }
  // Summary: median over rounds of each statistic; ratio to ddsperf's median where present.
  double base = 0;
  for (const auto& name : variants)
    if (parse_variant(name.rfind("old:", 0) == 0 ? name.substr(4) : name).mech == "ddsperf") {
      std::vector<double> m;
      for (const auto& r : results[name])
        if (r.ok) m.push_back(r.median);
      if (!m.empty()) base = stats(m).median;
      break;
    }
  std::printf(
      "summary (median over %d rounds)%s; cs/rt, cpu/rt: context switches and CPU time\n"
      "of both processes (all threads) per round trip\n",
      rounds, base > 0 ? ", ratio = median / ddsperf median" : "");
  for (const auto& name : variants) {
    std::vector<double> m, p, x, rt, cs, cpu;
    for (const auto& r : results[name])
      if (r.ok) {
        if (r.ping_cs >= 0 && r.pong_cs >= 0) {
          cs.push_back(r.ping_cs + r.pong_cs);
          cpu.push_back(r.ping_cpu + r.pong_cpu);
        }
        m.push_back(r.median);
        p.push_back(r.p99);
        x.push_back(r.max);
        rt.push_back(r.rate);
      }
    if (m.empty()) {
      std::printf("  %-28s FAILED\n", name.c_str());
      continue;
    }
    const double med = stats(m).median;
    std::printf("  %-28s median %7.1f µs  p99 %7.1f µs  max %8.1f µs  %6.0f rt/s", name.c_str(),
                med, stats(p).median, stats(x).median, stats(rt).median);
    if (base > 0) std::printf("  ratio %5.2f", med / base);
    if (!cs.empty())
      std::printf("  %4.1f cs/rt %5.0f µs cpu/rt", stats(cs).median, stats(cpu).median);
    std::printf("\n");
  }
  std::string cmd = "rm -rf " + dir;
  (void)std::system(cmd.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: latency_probe suite|ping|pong [options] (see the source)\n");
    return 2;
  }
  const std::string mode = argv[1];
  std::string variant = "runtime", old_bin, old_profile;
  int domain = 150, count = 3000, rounds = 3;
  double rate = 1000;
  // The default story: the old path rebuilt from raw Fast DDS (WaitSet, every status polled,
  // DDS deadline and liveliness timers, UDP + SHM), each mechanism alone, the runtime.
  std::vector<std::string> variants = {"ddsperf",     "waitset+poll+dl+lv+shm",
                                       "waitset+shm", "cv+shm",
                                       "pre+shm",     "inline+shm",
                                       "pre",         "inline",
                                       "runtime+shm", "runtime",
                                       "runtime+rt",  "ddsperf+rt"};
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string a = argv[i], val = argv[i + 1];
    if (a == "--variant")
      variant = val;
    else if (a == "--domain")
      domain = std::atoi(val.c_str());
    else if (a == "--count")
      count = std::atoi(val.c_str());
    else if (a == "--rate")
      rate = std::atof(val.c_str());
    else if (a == "--rounds")
      rounds = std::atoi(val.c_str());
    else if (a == "--old")
      old_bin = val;
    else if (a == "--old-profile")
      old_profile = val;
    else if (a == "--variants") {
      variants.clear();
      std::stringstream ss(val);
      std::string t;
      while (std::getline(ss, t, ',')) variants.push_back(t);
    } else {
      std::fprintf(stderr, "latency_probe: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  try {
    if (mode == "suite") return run_suite(rounds, count, rate, variants, old_bin, old_profile);
    if (mode == "ping") return run_ping(parse_variant(variant), domain, count, rate);
    if (mode == "pong") return run_pong(parse_variant(variant), domain, count);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "latency_probe: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "latency_probe: unknown mode %s\n", mode.c_str());
  return 2;
}
