#pragma once
// The loop every node runs: wakes on data, on status changes of its endpoints, on a timeout, or
// on stop (SIGINT/SIGTERM or request_stop()); or, with run(), runs the node's cycle in the DDS
// thread that delivered a loop sample (Wake::kInline). The endpoints' DDS listeners wake it through
// one futex word (no DDS WaitSet: see node_loop.cc and bench/README.md, latency).
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <thread>
#include <vector>

#include "pkm/runtime/endpoint.h"

namespace pkm::runtime {

class NodeLoop {
 public:
  NodeLoop();
  ~NodeLoop();
  NodeLoop(const NodeLoop&) = delete;
  NodeLoop& operator=(const NodeLoop&) = delete;

  using Wake = runtime::Wake;  // how an endpoint's data wakes the loop (endpoint.h)

  /// Watches an endpoint's data and status changes (call before the loop starts).
  void watch(detail::EndpointCore& endpoint, Wake wake = Wake::kOnData);
  template <class E>
  void watch(E& endpoint, Wake wake = Wake::kOnData) {
    watch(endpoint.core(), wake);
  }

  /// Blocks until something happened since the previous wait() began (a sample arrived on a
  /// kOnData endpoint, a status changed, stop) or `timeout` passed; returns false once stopped.
  /// Edge-triggered: samples left untaken do not wake it again, so take every waiting sample.
  bool wait(std::chrono::nanoseconds timeout);
  /// The loop in callback form: calls `cycle` after every wake-up wait() would have had (and,
  /// for kInline endpoints, on every sample, in the thread that delivered it) until it returns
  /// false or the loop stops. `cycle` never runs concurrently with itself; like the body of a
  /// wait() loop it takes everything waiting. In a DDS thread it must not block; an exception
  /// it throws ends the loop and is rethrown here.
  void run(std::chrono::nanoseconds timeout, const std::function<bool()>& cycle);

  /// The status changes of every watched endpoint since the last call.
  const std::vector<EndpointEvent>& drain_events();

  /// Thread-safe; also what SIGINT/SIGTERM do once handle_shutdown_signals() ran.
  void request_stop() noexcept;
  bool stopped() const noexcept { return stopped_.load(); }

  /// How the node ends on SIGINT/SIGTERM (request_shutdown()). kStop: the loop stops at once.
  /// kBringToRest (the plant and the supervisor, once running): only shutdown_requested()
  /// becomes true, so that the node brings the robot to rest before it returns; the loop stops
  /// by itself on a second signal or `kShutdownGrace` after the first.
  enum class OnShutdown { kStop, kBringToRest };
  static constexpr std::chrono::seconds kShutdownGrace{10};
  void set_on_shutdown(OnShutdown how) noexcept { on_shutdown_.store(how); }
  bool brings_to_rest() const noexcept { return on_shutdown_.load() == OnShutdown::kBringToRest; }
  /// Thread-safe: what SIGINT/SIGTERM do (a composed process's host calls it for each node).
  void request_shutdown() noexcept;
  bool shutdown_requested() const noexcept { return shutdown_requested_.load(); }

  /// Blocks SIGINT/SIGTERM in this thread (call it first in main(), before any other thread
  /// exists, so every thread inherits the mask) and starts a thread that turns them into
  /// request_stop() — no work in a signal handler.
  void handle_shutdown_signals();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<detail::EndpointCore*> endpoints_;
  std::vector<EndpointEvent> events_;
  std::atomic<bool> stopped_{false};
  std::atomic<bool> shutdown_requested_{false};
  std::atomic<OnShutdown> on_shutdown_{OnShutdown::kStop};
  std::thread signal_thread_;
};

}  // namespace pkm::runtime
