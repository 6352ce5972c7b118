// EventQueue: what a node's cycle hands its reporter thread.
#include "event_queue.h"

#include <gtest/gtest.h>

#include <set>
#include <thread>
#include <vector>

#include "pkm/testing/allocation_counter.h"

namespace pkm::cell {
namespace {

msg::Event event(std::uint64_t seq) {
  msg::Event e;
  e.seq(seq);
  e.node("supervisor");
  e.text("controller 'a' lost: no effort for 5 cycles");
  return e;
}

TEST(EventQueue, EventsComeOutInOrderAndAFullQueueCountsWhatItDrops) {
  EventQueue queue(4);
  for (std::uint64_t k = 0; k < 6; ++k) (void)queue.push(event(k));
  EXPECT_EQ(queue.dropped(), 2u);
  msg::Event e;
  for (std::uint64_t k = 0; k < 4; ++k) {
    ASSERT_TRUE(queue.pop(e));
    EXPECT_EQ(e.seq(), k);
    EXPECT_STREQ(e.text().c_str(), "controller 'a' lost: no effort for 5 cycles");
  }
  EXPECT_FALSE(queue.pop(e));
  EXPECT_TRUE(queue.push(event(9))) << "room again";
}

TEST(EventQueue, PushAndPopAllocateNothing) {
  EventQueue queue(64);
  const msg::Event e = event(1);
  msg::Event out;
  testing::AllocationScope scope;
  for (int round = 0; round < 100; ++round) {
    for (int i = 0; i < 50; ++i) (void)queue.push(e);
    while (queue.pop(out)) {
    }
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

TEST(EventQueue, ARaiserOnAnyThreadReachesTheReporterOnce) {
  EventQueue queue(1 << 14);
  constexpr int kThreads = 4, kEach = 2000;
  std::set<std::uint64_t> seen;
  std::thread reporter([&] {
    msg::Event e;
    std::uint32_t rung = 0;
    while (seen.size() < kThreads * kEach) {
      while (queue.pop(e)) seen.insert(e.seq());
      if (seen.size() < kThreads * kEach) rung = queue.wait(rung);
    }
  });
  std::vector<std::thread> raisers;
  for (int t = 0; t < kThreads; ++t)
    raisers.emplace_back([&, t] {
      for (int i = 0; i < kEach; ++i)
        (void)queue.push(event(static_cast<std::uint64_t>(t * kEach + i)));
    });
  for (auto& r : raisers) r.join();
  reporter.join();
  EXPECT_EQ(seen.size(), static_cast<std::size_t>(kThreads * kEach));
  EXPECT_EQ(queue.dropped(), 0u);
}

}  // namespace
}  // namespace pkm::cell
