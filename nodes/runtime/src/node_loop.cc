#include "pkm/runtime/node_loop.h"

#include <pthread.h>
#include <csignal>

#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>

namespace pkm::runtime {

using namespace eprosima::fastdds::dds;

struct NodeLoop::Impl {
  WaitSet waitset;
  GuardCondition wake;
  ConditionSeq active;
};

NodeLoop::NodeLoop() : impl_(std::make_unique<Impl>()) {
  impl_->waitset.attach_condition(impl_->wake);
  events_.reserve(64);
}

NodeLoop::~NodeLoop() {
  request_stop();
  if (signal_thread_.joinable()) {
    pthread_kill(signal_thread_.native_handle(), SIGTERM);  // releases sigwait
    signal_thread_.join();
  }
  for (auto* e : endpoints_)
    impl_->waitset.detach_condition(*static_cast<StatusCondition*>(e->status_condition()));
  impl_->waitset.detach_condition(impl_->wake);
}

void NodeLoop::watch(detail::EndpointCore& endpoint) {
  endpoints_.push_back(&endpoint);
  impl_->waitset.attach_condition(*static_cast<StatusCondition*>(endpoint.status_condition()));
}

bool NodeLoop::wait(std::chrono::nanoseconds timeout) {
  if (stopped_) return false;
  const auto s = std::chrono::duration_cast<std::chrono::seconds>(timeout);
  const auto ns = timeout - s;
  impl_->active.clear();
  impl_->waitset.wait(impl_->active,
                      eprosima::fastrtps::Duration_t(static_cast<int32_t>(s.count()),
                                                     static_cast<uint32_t>(ns.count())));
  return !stopped_;
}

const std::vector<EndpointEvent>& NodeLoop::drain_events() {
  events_.clear();
  for (auto* e : endpoints_) e->poll_events(events_);
  return events_;
}

void NodeLoop::request_stop() noexcept {
  stopped_ = true;
  impl_->wake.set_trigger_value(true);
}

void NodeLoop::handle_shutdown_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  signal_thread_ = std::thread([this, set] {
    int signal = 0;
    sigwait(&set, &signal);
    request_stop();
  });
}

}  // namespace pkm::runtime
