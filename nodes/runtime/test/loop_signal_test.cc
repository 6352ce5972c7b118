// The inline-cycle dispatch of NodeLoop::run (runtime/src/loop_signal.h), hammered from several
// threads as DDS receive threads and the node thread would: the cycle never runs concurrently
// with itself, every dispatch is followed by a cycle that started after it, and an exception
// thrown by the cycle ends the loop instead of escaping into a DDS thread.
#include <sched.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "loop_signal.h"

namespace {

using pkm::runtime::detail::LoopSignal;

TEST(LoopSignal, CyclesNeverOverlapAndEveryDispatchIsFollowedByACycle) {
  LoopSignal signal;
  std::atomic<int> inside{0}, overlaps{0};
  std::atomic<long> tickets{0};     // a dispatch takes the next ticket before dispatching
  std::atomic<long> last_seen{-1};  // the newest ticket a cycle saw when it started
  long cycles = 0;                  // written only inside the cycle
  const std::function<bool()> cycle = [&] {
    if (inside.fetch_add(1) != 0) overlaps.fetch_add(1);
    last_seen.store(tickets.load() - 1);
    ++cycles;
    for (int i = 0; i < 200; ++i) asm volatile("" ::: "memory");  // some work, not optimised out
    inside.fetch_sub(1);
    return true;
  };
  signal.cycle = &cycle;
  signal.active.store(true);
  constexpr int kThreads = 4, kDispatches = 20000;
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&] {
      for (int i = 0; i < kDispatches; ++i) {
        tickets.fetch_add(1);
        signal.dispatch();
      }
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(overlaps.load(), 0);
  EXPECT_FALSE(signal.busy.load());
  // The last dispatch (ticket kThreads·kDispatches − 1) was followed by a cycle that saw it.
  EXPECT_EQ(last_seen.load(), kThreads * kDispatches - 1);
  // Dispatches that came while a cycle ran were folded into the next one, never lost or queued.
  EXPECT_GE(cycles, 1);
  EXPECT_LE(cycles, kThreads * kDispatches);
  std::printf("[figure] %d dispatches from %d threads ran %ld cycles\n", kThreads * kDispatches,
              kThreads, cycles);
}

// A lost dispatch is only visible when no later one masks it: rounds of two simultaneous
// dispatches (as a state and an effort arriving together), each round checked once quiet.
// (Without dispatch()'s re-check after releasing `busy`, about one run in three fails here.)
TEST(LoopSignal, NoRoundOfConcurrentDispatchesIsLost) {
  LoopSignal signal;
  std::atomic<long> tickets{0}, last_seen{-1};
  const std::function<bool()> cycle = [&] {
    last_seen.store(tickets.load() - 1);
    return true;
  };
  signal.cycle = &cycle;
  signal.active.store(true);
  constexpr int kRounds = 5000;
  std::atomic<int> round{0}, done{0};
  auto worker = [&] {
    for (int r = 1; r <= kRounds; ++r) {
      while (round.load() < r) std::this_thread::yield();
      tickets.fetch_add(1);
      signal.dispatch();
      done.fetch_add(1);
    }
  };
  std::thread a(worker), b(worker);
  int lost = 0;
  for (int r = 1; r <= kRounds; ++r) {
    round.store(r);
    while (done.load() < 2 * r) std::this_thread::yield();
    // Both dispatches returned: a cycle that started after both tickets has run, or runs now.
    while (signal.busy.load()) std::this_thread::yield();
    if (last_seen.load() != tickets.load() - 1) ++lost;
  }
  a.join();
  b.join();
  EXPECT_EQ(lost, 0) << "of " << kRounds << " rounds";
}

TEST(LoopSignal, NothingRunsWhenTheLoopIsNotRunningAndAThrowEndsIt) {
  LoopSignal signal;
  int calls = 0;
  const std::function<bool()> cycle = [&]() -> bool {
    ++calls;
    throw std::runtime_error("cycle failed");
  };
  signal.cycle = &cycle;
  signal.deliver();  // not active: only wakes the node thread
  EXPECT_EQ(calls, 0);
  EXPECT_TRUE(signal.consume());
  signal.active.store(true);
  signal.deliver();  // runs the cycle here; its exception is kept, not thrown into the caller
  EXPECT_EQ(calls, 1);
  EXPECT_TRUE(signal.finished.load());
  ASSERT_TRUE(signal.error);
  EXPECT_THROW(std::rethrow_exception(signal.error), std::runtime_error);
  EXPECT_TRUE(signal.consume());  // and the node thread was woken to end run()
  signal.dispatch();              // finished: no further cycle
  EXPECT_EQ(calls, 1);
}

}  // namespace

// close() waits for a cycle in progress in a thread of lower SCHED_FIFO priority on the same CPU
// (in a composed process the controller's thread runs the supervisor's cycle). It used to
// yield, which never lets a lower priority run: the closing thread spun and never returned.
TEST(LoopSignal, ACloseWaitsForACycleInALowerPriorityThreadOnItsCpu) {
  auto realtime = [](int priority) {
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(0, &one);
    sched_param p{};
    p.sched_priority = priority;
    // The priority first: a thread moved to CPU 0 at SCHED_OTHER waits behind one spinning there.
    return sched_setscheduler(0, SCHED_FIFO, &p) == 0 &&
           sched_setaffinity(0, sizeof one, &one) == 0;
  };
  {  // needs CAP_SYS_NICE: try it in a throwaway thread
    bool can = false;
    std::thread([&] { can = realtime(1); }).join();
    if (!can) GTEST_SKIP() << "no SCHED_FIFO here";
  }
  LoopSignal signal;
  std::atomic<bool> inside{false}, closed{false};
  const std::function<bool()> cycle = [&] {
    inside.store(true);
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(20);
    while (std::chrono::steady_clock::now() < until) asm volatile("" ::: "memory");
    return true;
  };
  signal.cycle = &cycle;
  signal.active.store(true);
  std::thread low([&] {
    (void)realtime(10);
    signal.dispatch();
  });
  std::thread high([&] {
    (void)realtime(20);
    while (!inside.load()) std::this_thread::sleep_for(std::chrono::microseconds(100));
    signal.close();  // preempts `low` mid-cycle, on its CPU
    closed.store(true);
  });
  // The watchdog: this thread is not realtime, so it runs on the other CPU (or in the 5 % the
  // kernel keeps for others) — a spinning close() would leave the test hanging here.
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!closed.load() && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (!closed.load()) {
    ADD_FAILURE() << "close() did not return within 5 s: it spins while a lower-priority thread "
                     "holds the cycle";
    std::fflush(nullptr);
    std::_Exit(1);  // the spinning thread cannot be joined
  }
  high.join();
  low.join();
  EXPECT_FALSE(signal.busy.load());
}
