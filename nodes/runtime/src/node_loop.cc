#include "pkm/runtime/node_loop.h"

#include <pthread.h>
#include <cerrno>
#include <csignal>
#include <thread>

#include "backend.h"  // mono_ns
#include "loop_signal.h"

namespace pkm::runtime {

// No DDS WaitSet: each watched endpoint's DDS listener notifies one futex word (loop_signal.h).
// Fast DDS 2.9's WaitSet woke the node thread through a condition variable after the receive
// thread had triggered a StatusCondition under its locks, and the woken thread then evaluated
// every condition (more locks): measured by nodes/runtime/test/latency_probe, that path cost
// several extra context switches per hop.
struct NodeLoop::Impl {
  std::shared_ptr<detail::LoopSignal> signal = std::make_shared<detail::LoopSignal>();
};

NodeLoop::NodeLoop() : impl_(std::make_unique<Impl>()) {
  events_.reserve(64);
}

NodeLoop::~NodeLoop() {
  request_stop();
  if (signal_thread_.joinable()) {
    pthread_kill(signal_thread_.native_handle(), SIGTERM);  // releases sigwait
    signal_thread_.join();
  }
  // The endpoints may already be gone (they are usually declared after the loop): nothing of
  // theirs is touched here; each keeps the signal alive for its listener.
}

void NodeLoop::watch(detail::EndpointCore& endpoint, Wake wake) {
  endpoints_.push_back(&endpoint);
  endpoint.attach(impl_->signal, wake);
}

void NodeLoop::run(std::chrono::nanoseconds timeout, const std::function<bool()>& cycle) {
  auto& s = *impl_->signal;
  s.cycle = &cycle;
  s.finished.store(false);
  s.error = nullptr;
  s.active.store(true);
  s.dispatch();  // the first cycle at once, as a wait() loop's first pass would after its wait
  while (!stopped_ && !s.finished.load()) {
    s.wait(timeout);
    if (stopped_) break;
    s.dispatch();
  }
  // No cycle may start once we return (the node tears down what it uses): close, then wait for
  // one in progress in a DDS thread.
  s.close();
  s.cycle = nullptr;
  if (s.error) std::rethrow_exception(s.error);
}

bool NodeLoop::wait(std::chrono::nanoseconds timeout) {
  if (stopped_) return false;
  // Edge-triggered: returns at once only if something happened since the previous wait() began
  // (a sample arrived, a status changed, stop). A sample left untaken does not make it return
  // again — the WaitSet's level trigger did, and a node that drains a reader only once per
  // cycle (the plant's statuses) then spun until its deadline: with SCHED_FIFO that spin starved
  // the other threads on its CPU, its own DDS receive thread included. Nodes take everything.
  impl_->signal->wait(timeout);
  return !stopped_;
}

const std::vector<EndpointEvent>& NodeLoop::drain_events() {
  events_.clear();
  const std::int64_t now = detail::mono_ns();  // once for every endpoint
  for (auto* e : endpoints_) e->poll_events(events_, now);
  return events_;
}

void NodeLoop::request_stop() noexcept {
  stopped_ = true;
  impl_->signal->notify();
}

void NodeLoop::request_shutdown() noexcept {
  if (!brings_to_rest() || shutdown_requested_.exchange(true)) {
    request_stop();  // a node that ends at once, or the second request
    return;
  }
  impl_->signal->notify();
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
    if (stopped_) return;  // the destructor's wake-up
    request_shutdown();
    // Bringing the robot to rest: a second signal, or the grace, ends the loop regardless.
    const timespec grace{kShutdownGrace.count(), 0};
    while (!stopped_ && sigtimedwait(&set, nullptr, &grace) < 0 && errno == EINTR) {
    }
    request_stop();
  });
}

}  // namespace pkm::runtime
