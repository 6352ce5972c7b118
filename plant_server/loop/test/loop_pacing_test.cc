// LoopPacing with a fake clock: realtime cycles start on an absolute grid; a cycle more than a
// period late slips the clock (counted, summed, the grid shifted), one at most a period late
// does not; lockstep is unpaced or capped, and never slips.
#include "pkm/plant_server/loop_pacing.h"

#include <gtest/gtest.h>

namespace pkm::plant_server {
namespace {

using namespace std::chrono_literals;
using std::chrono::nanoseconds;

/// Time moves only when told, or when the loop sleeps until a later time.
class FakeClock final : public LoopClock {
 public:
  time_point now() noexcept override { return t; }
  void sleep_until(time_point until) noexcept override {
    ++sleeps;
    if (until > t) t = until;
  }
  time_point t = time_point{} + 1h;
  int sleeps = 0;
};

// A period exact in binary (k·dt·1e9 is then an exact integer: the grid has no rounding).
constexpr double kDt = 0.25;
constexpr auto kPeriod = 250ms;

TEST(LoopPacing, OnTimeRealtimeCyclesStartOnTheGridAndNeverSlip) {
  FakeClock clock;
  LoopPacing pacing(true, kDt, 0, clock);
  clock.t += 5s;  // cycle 0 waits for its command as long as it takes
  pacing.first_cycle_answered();
  const auto start = clock.t;
  for (int k = 1; k <= 1000; ++k) {
    clock.t += 75ms;  // the cycle's work
    const auto s = pacing.begin_cycle(k);
    EXPECT_FALSE(s.slipped) << k;
    ASSERT_EQ(clock.t, start + k * kPeriod) << k;  // slept until its start
    EXPECT_EQ(pacing.cycle_start(), start + k * kPeriod);
    EXPECT_EQ(pacing.command_deadline(), start + k * kPeriod + 225ms);  // 90 %
  }
  EXPECT_EQ(pacing.clock_slips(), 0);
  EXPECT_EQ(pacing.slipped(), 0ns);
}

TEST(LoopPacing, UpToAPeriodLateTheCycleCatchesUpOnTheGrid) {
  FakeClock clock;
  LoopPacing pacing(true, kDt, 0, clock);
  pacing.first_cycle_answered();
  const auto start = clock.t;
  clock.t = start + 2 * kPeriod + kPeriod;  // cycle 2 exactly one period late: not a slip
  const auto s = pacing.begin_cycle(2);
  EXPECT_FALSE(s.slipped);
  EXPECT_EQ(pacing.cycle_start(), start + 2 * kPeriod);  // on the grid, its deadline passed
  EXPECT_EQ(clock.t, start + 3 * kPeriod);               // no wait
  (void)pacing.begin_cycle(3);
  EXPECT_EQ(clock.t, start + 3 * kPeriod);
  (void)pacing.begin_cycle(4);
  EXPECT_EQ(clock.t, start + 4 * kPeriod);  // back on time
  EXPECT_EQ(pacing.clock_slips(), 0);
}

TEST(LoopPacing, MoreThanAPeriodLateTheClockSlipsAndTheGridMoves) {
  FakeClock clock;
  LoopPacing pacing(true, kDt, 0, clock);
  pacing.first_cycle_answered();
  const auto start = clock.t;
  clock.t = start + 5 * kPeriod + 3s;  // a stall of the plant's process before cycle 5
  const auto s = pacing.begin_cycle(5);
  EXPECT_TRUE(s.slipped);
  EXPECT_EQ(s.late, 3s);
  EXPECT_TRUE(s.worth_logging);
  EXPECT_EQ(pacing.cycle_start(), clock.t);  // starts now, with a full budget for its command
  EXPECT_EQ(pacing.command_deadline(), clock.t + 225ms);
  EXPECT_EQ(pacing.clock_slips(), 1);
  EXPECT_EQ(pacing.slipped(), 3s);
  (void)pacing.begin_cycle(6);
  EXPECT_EQ(clock.t, start + 6 * kPeriod + 3s);  // every later cycle as late
  clock.t += 2 * kPeriod + 1ns;  // cycle 7 (due in a period): a nanosecond more than a period late
  const auto again = pacing.begin_cycle(7);
  EXPECT_TRUE(again.slipped);
  EXPECT_EQ(again.late, kPeriod + 1ns);
  EXPECT_EQ(pacing.clock_slips(), 2);
  EXPECT_EQ(pacing.slipped(), 3s + kPeriod + 1ns);
}

TEST(LoopPacing, TheFirstTwentySlipsAndEveryHundredthAreWorthALogLine) {
  FakeClock clock;
  LoopPacing pacing(true, kDt, 0, clock);
  pacing.first_cycle_answered();
  int logged = 0;
  for (int k = 1; k <= 300; ++k) {
    clock.t += 3 * kPeriod;  // every cycle late
    const auto s = pacing.begin_cycle(k);
    ASSERT_TRUE(s.slipped) << k;
    logged += s.worth_logging;
    EXPECT_EQ(s.worth_logging, k <= 20 || k % 100 == 0) << k;
  }
  EXPECT_EQ(logged, 23);
  EXPECT_EQ(pacing.clock_slips(), 300);
}

TEST(LoopPacing, UnpacedLockstepNeverWaitsNorSlips) {
  FakeClock clock;
  LoopPacing pacing(false, kDt, 0, clock);
  EXPECT_FALSE(pacing.paced());
  pacing.first_cycle_answered();
  const auto start = clock.t;
  for (int k = 1; k < 100; ++k) {
    clock.t += 10 * kPeriod;  // a slow graph: ten periods a cycle
    EXPECT_FALSE(pacing.begin_cycle(k).slipped);
  }
  EXPECT_EQ(clock.t, start + 99 * 10 * kPeriod);
  EXPECT_EQ(clock.sleeps, 0);
  EXPECT_EQ(pacing.clock_slips(), 0);
}

TEST(LoopPacing, CappedLockstepRunsNoFasterThanItsCapAndNeverSlips) {
  FakeClock clock;
  LoopPacing pacing(false, kDt, 2.0, clock);  // 500 ms a cycle at least
  EXPECT_TRUE(pacing.paced());
  pacing.first_cycle_answered();
  const auto start = clock.t;
  for (int k = 1; k <= 10; ++k) {
    clock.t += 10ms;  // a fast graph
    (void)pacing.begin_cycle(k);
    EXPECT_EQ(clock.t, start + k * 500ms) << k;
  }
  // A slow cycle (the graph waited 10 s): no slip in lockstep, and the next ones do not race to
  // catch up (before, cycles 12 to 30 started at once): still at most the cap.
  clock.t += 10s;
  const auto late = clock.t;
  EXPECT_FALSE(pacing.begin_cycle(11).slipped);
  EXPECT_EQ(pacing.cycle_start(), late);
  for (int k = 12; k <= 20; ++k) {
    clock.t += 10ms;
    EXPECT_FALSE(pacing.begin_cycle(k).slipped);
    EXPECT_EQ(clock.t, late + (k - 11) * 500ms) << k;
  }
  EXPECT_EQ(pacing.clock_slips(), 0);
}

TEST(LoopPacing, TheGridStartsWhenCycleZerosCommandArrives) {
  FakeClock clock;
  LoopPacing pacing(true, kDt, 0, clock);
  clock.t += 20s;  // waiting for the first command: not a slip
  pacing.first_cycle_answered();
  const auto start = clock.t;
  EXPECT_FALSE(pacing.begin_cycle(1).slipped);
  EXPECT_EQ(clock.t, start + kPeriod);
  EXPECT_EQ(pacing.clock_slips(), 0);
}

}  // namespace
}  // namespace pkm::plant_server
