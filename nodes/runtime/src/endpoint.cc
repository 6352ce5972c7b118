#include "pkm/runtime/endpoint.h"

#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/status/StatusMask.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include <algorithm>

#include "participant_impl.h"

namespace pkm::runtime::detail {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;

namespace {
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
  // and the shared-memory transport keeps same-host traffic cheap anyway.
  q.data_sharing().off();
  constexpr int kInstances = 16;  // keyed topics: controllers, nodes
  q.resource_limits().max_instances = kInstances;
  q.resource_limits().max_samples = samples * kInstances;
  q.resource_limits().max_samples_per_instance = samples;
  q.resource_limits().allocated_samples = std::min(samples, 100);
  if (t.deadline_s > 0) q.deadline().period = Duration_t(t.deadline_s);
  if (t.liveliness_lease_s > 0) {
    q.liveliness().kind = AUTOMATIC_LIVELINESS_QOS;
    q.liveliness().lease_duration = Duration_t(t.liveliness_lease_s);
    q.liveliness().announcement_period = Duration_t(t.liveliness_lease_s / 3.0);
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
}  // namespace

struct EndpointCore::Impl {
  Role role;
  DataWriter* writer = nullptr;
  DataReader* reader = nullptr;
  Participant::Impl* participant = nullptr;
  // Last totals seen, to report changes.
  int deadline = 0, liveliness = 0, incompatible = 0, lost = 0, alive = 0, not_alive = 0;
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
  const StatusMask interesting =
      role == Role::kWriter
          ? StatusMask::offered_deadline_missed()
                << StatusMask::liveliness_lost() << StatusMask::offered_incompatible_qos()
                << StatusMask::publication_matched()
          : StatusMask::data_available()
                << StatusMask::requested_deadline_missed() << StatusMask::liveliness_changed()
                << StatusMask::requested_incompatible_qos() << StatusMask::subscription_matched()
                << StatusMask::sample_lost();
  if (role == Role::kWriter) {
    DataWriterQos wq = p.publisher->get_default_datawriter_qos();
    apply(q, wq);
    impl_->writer = p.publisher->create_datawriter(t, wq, nullptr, StatusMask::none());
    if (!impl_->writer) throw RuntimeError(who + "cannot create the writer");
    impl_->writer->get_statuscondition().set_enabled_statuses(interesting);
  } else {
    DataReaderQos rq = p.subscriber->get_default_datareader_qos();
    apply(q, rq);
    impl_->reader = p.subscriber->create_datareader(t, rq, nullptr, StatusMask::none());
    if (!impl_->reader) throw RuntimeError(who + "cannot create the reader");
    impl_->reader->get_statuscondition().set_enabled_statuses(interesting);
  }
}

EndpointCore::~EndpointCore() {
  if (impl_->writer) impl_->participant->publisher->delete_datawriter(impl_->writer);
  if (impl_->reader) impl_->participant->subscriber->delete_datareader(impl_->reader);
}

bool EndpointCore::write(const void* sample) noexcept {
  return impl_->writer && impl_->writer->write(const_cast<void*>(sample));
}

bool EndpointCore::take(void* sample) noexcept {
  if (!impl_->reader) return false;
  SampleInfo info;
  while (impl_->reader->take_next_sample(sample, &info) == ReturnCode_t::RETCODE_OK)
    if (info.valid_data) return true;  // skip dispose/unregister notifications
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
  if (s.writer) {
    OfferedDeadlineMissedStatus d;
    s.writer->get_offered_deadline_missed_status(d);
    report(K::kDeadlineMissed, d.total_count, s.deadline);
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
    RequestedDeadlineMissedStatus d;
    s.reader->get_requested_deadline_missed_status(d);
    report(K::kDeadlineMissed, d.total_count, s.deadline);
    LivelinessChangedStatus l;
    s.reader->get_liveliness_changed_status(l);
    if (l.alive_count != s.alive || l.not_alive_count != s.not_alive)
      out.push_back({K::kLivelinessChanged, topic_, l.alive_count, l.alive_count - s.alive,
                     std::to_string(l.not_alive_count) + " not alive"});
    s.alive = l.alive_count;
    s.not_alive = l.not_alive_count;
    RequestedIncompatibleQosStatus q;
    s.reader->get_requested_incompatible_qos_status(q);
    report(K::kIncompatibleQos, q.total_count, s.incompatible, policy_name(q.last_policy_id));
    SampleLostStatus sl;
    s.reader->get_sample_lost_status(sl);
    report(K::kSampleLost, sl.total_count, s.lost);
    SubscriptionMatchedStatus m;
    s.reader->get_subscription_matched_status(m);
    report_matched(m.current_count);
  }
}

}  // namespace pkm::runtime::detail
