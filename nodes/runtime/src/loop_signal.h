#pragma once
// The NodeLoop's wake-up: one futex word. DDS listener callbacks (receive and event threads)
// notify it; the node thread waits on it. A notify costs one atomic exchange and, only when the
// node thread is asleep, one FUTEX_WAKE — no mutex, no condition variable, nothing for the node
// thread to contend on when it wakes. Private to nodes/runtime (Linux).
#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <climits>
#include <cstdint>
#include <ctime>
#include <exception>
#include <functional>
#include <thread>

namespace pkm::runtime::detail {

struct LoopSignal {
  std::atomic<std::uint32_t> word{0};  // 1: something happened since the last wait
  std::atomic<int> sleepers{0};

  void notify() noexcept {
    if (word.exchange(1) == 0 && sleepers.load() > 0)
      syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), FUTEX_WAKE_PRIVATE, INT_MAX,
              nullptr, nullptr, 0);
  }

  /// True (and consumed) when notified since the last call.
  bool consume() noexcept { return word.exchange(0) != 0; }

  /// Sleeps until notified or `timeout` passed; consumes the notification.
  void wait(std::chrono::nanoseconds timeout) noexcept {
    if (consume()) return;
    if (timeout.count() <= 0) return;
    timespec ts{static_cast<time_t>(timeout.count() / 1000000000),
                static_cast<long>(timeout.count() % 1000000000)};
    sleepers.fetch_add(1);
    // A notify between consume() and here either sees sleepers > 0 and wakes us, or set the
    // word first, in which case FUTEX_WAIT returns at once (it only sleeps while word == 0).
    syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), FUTEX_WAIT_PRIVATE, 0, &ts, nullptr,
            0);
    sleepers.fetch_sub(1);
    consume();
  }

  // --- inline cycles (NodeLoop::run with Wake::kInline endpoints) ---------------------------
  // Whoever calls dispatch() — the node thread after a wake-up, or a DDS thread that just
  // delivered a sample to an inline endpoint — runs the node's cycle unless another thread is
  // running it; that one then runs it once more. So the cycle never runs concurrently, every
  // dispatch is followed by a complete cycle, and a DDS thread never waits (no lock).
  const std::function<bool()>* cycle = nullptr;  // set before `active`
  std::atomic<bool> active{false};               // NodeLoop::run() is running
  std::atomic<bool> finished{false};             // the cycle returned false (or threw)
  std::atomic<bool> busy{false};                 // a thread is in the cycle
  std::atomic<bool> again{false};                // a dispatch since the runner last started a cycle
  std::exception_ptr error;  // thrown by the cycle in a DDS thread; run() rethrows it

  /// From a DDS thread: runs the cycle here when the loop runs, else wakes the node thread.
  void deliver() noexcept {
    if (active.load())
      dispatch();
    else
      notify();
  }

  /// Ends the inline cycles: none starts after this returns, and the one in progress (in any
  /// thread) has ended. It sleeps, never yields, while it waits: the cycle in progress may be in
  /// a thread of lower SCHED_FIFO priority on this CPU (a composed process: the controller's
  /// thread runs the supervisor's cycle), which a yield never lets run — the waiting thread spun
  /// at 95 % of the CPU and its process never ended (test: loop_signal_test, ACloseWaits…).
  void close() noexcept {
    active.store(false);
    while (busy.load()) std::this_thread::sleep_for(std::chrono::microseconds(50));
  }

  void dispatch() noexcept {
    again.store(true);
    for (;;) {
      bool idle = false;
      if (!busy.compare_exchange_strong(idle, true)) return;  // the runner will run it again
      while (again.exchange(false)) {
        if (!active.load() || finished.load()) continue;
        try {
          if (!(*cycle)()) {
            finished.store(true);
            notify();  // run() returns
          }
        } catch (...) {
          error = std::current_exception();
          finished.store(true);
          notify();
        }
      }
      busy.store(false);
      if (!again.load()) return;  // else a dispatch came in after our last check: run it
    }
  }
};

}  // namespace pkm::runtime::detail
