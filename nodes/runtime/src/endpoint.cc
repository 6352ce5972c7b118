#include "pkm/runtime/endpoint.h"

#include <chrono>
#include <cstdlib>
#include <cstring>

#include "backend.h"

namespace pkm::runtime::detail {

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

EndpointCore::EndpointCore(Participant& participant, Role role, std::string_view topic,
                           TopicKind kind, std::unique_ptr<TypeSupportHandle> type,
                           int history_depth, double deadline_s)
    : topic_(participant.topic_name(topic)) {
  EndpointRequest r;
  r.role = role;
  r.topic = topic_;
  r.who = "node " + participant.config().node_name + ", topic " + topic_ + ": ";
  r.kind = kind;
  r.qos = qos_for(kind, participant.config().period_s);
  if (role == Role::kReader && history_depth > 0) r.qos.history_depth = history_depth;
  if (role == Role::kReader && deadline_s > 0) r.qos.deadline_s = deadline_s;
  r.type = std::move(type);
  impl_ = participant.impl().make_endpoint(std::move(r));
}

EndpointCore::~EndpointCore() = default;

bool EndpointCore::write(const void* sample) noexcept {
  return impl_->write(sample);
}
bool EndpointCore::wait_for_acks(std::chrono::nanoseconds timeout) {
  return impl_->wait_for_acks(timeout);
}
bool EndpointCore::take(void* sample, std::uint64_t* writer) noexcept {
  return impl_->take(sample, writer);
}
void EndpointCore::poll_events(std::vector<EndpointEvent>& out) {
  impl_->poll_events(out, mono_ns());
}
void EndpointCore::poll_events(std::vector<EndpointEvent>& out, std::int64_t now_ns) {
  impl_->poll_events(out, now_ns);
}
bool EndpointCore::take_gone_writer(std::uint64_t& writer) noexcept {
  return impl_->take_gone_writer(writer);
}
std::uint64_t EndpointCore::participant_key(std::uint64_t writer) const noexcept {
  return impl_->participant_key(writer);
}
std::string EndpointCore::writer_guid(std::uint64_t writer) const {
  return impl_->writer_guid(writer);
}
int EndpointCore::matched() const {
  return impl_->matched();
}
int EndpointCore::local_matched() const {
  return impl_->local_matched();
}
void EndpointCore::attach(const std::shared_ptr<LoopSignal>& signal, Wake wake) {
  impl_->attach(signal, wake);
}
bool EndpointCore::readable() const noexcept {
  return impl_->readable();
}

}  // namespace pkm::runtime::detail
