// DriveGuard: the drives' watchdog latches until a fault reset (CiA 402: fault → fault reset →
// switch on disabled → operation enabled); a second command writer latches for the run.
#include "pkm/plant_server/drive_guard.h"

#include <gtest/gtest.h>

#include "pkm/testing/allocation_counter.h"

namespace {

using pkm::plant_server::DriveGuard;
using State = DriveGuard::State;
constexpr bool kReset = true;

TEST(DriveGuard, ACommandIsHeldForHoldCyclesThenTorqueIsOffOnce) {
  DriveGuard g(3);
  EXPECT_FALSE(g.cycle(true, false, false).timed_out);
  for (int k = 1; k <= 3; ++k) {
    EXPECT_FALSE(g.cycle(false, false, false).timed_out) << k;
    EXPECT_TRUE(g.torque_allowed()) << k;  // the last command held
  }
  EXPECT_TRUE(g.cycle(false, false, false).timed_out);  // the 4th missed: the event
  EXPECT_FALSE(g.torque_allowed());
  EXPECT_TRUE(g.drive_fault());
  EXPECT_FALSE(g.cycle(false, false, false).timed_out);  // raised once
}

TEST(DriveGuard, TorqueDoesNotComeBackWithTheCommandsButAfterAFaultReset) {
  DriveGuard g(2);
  for (int k = 0; k < 3; ++k) (void)g.cycle(false, false, false);
  ASSERT_TRUE(g.drive_fault());
  const auto back = g.cycle(true, false, false);
  EXPECT_TRUE(back.commands_back);
  EXPECT_FALSE(g.torque_allowed());
  for (int k = 0; k < 100; ++k) {
    (void)g.cycle(true, false, false);
    ASSERT_FALSE(g.torque_allowed()) << k;
  }
  const auto reset = g.cycle(true, kReset, false);
  EXPECT_TRUE(reset.fault_reset);
  EXPECT_FALSE(g.drive_fault());
  EXPECT_FALSE(g.torque_allowed());  // the reset command itself: no torque
  (void)g.cycle(true, false, false);
  EXPECT_TRUE(g.torque_allowed());
}

TEST(DriveGuard, AResetWithoutAFaultChangesNothing) {
  DriveGuard g(2);
  const auto c = g.cycle(true, kReset, false);
  EXPECT_FALSE(c.fault_reset);
  EXPECT_TRUE(g.torque_allowed());
}

TEST(DriveGuard, ALostSupervisorIsTorqueOffAtOnceAndLatches) {
  DriveGuard g(100);
  const auto c = g.cycle(false, false, true);
  EXPECT_TRUE(c.supervisor_lost);
  EXPECT_FALSE(g.torque_allowed());
  EXPECT_FALSE(g.cycle(false, false, true).supervisor_lost);  // raised once
  (void)g.cycle(true, false, false);
  EXPECT_FALSE(g.torque_allowed());  // latched
  (void)g.cycle(true, kReset, false);
  (void)g.cycle(true, false, false);
  EXPECT_TRUE(g.torque_allowed());
}

TEST(DriveGuard, ASecondCommandWriterLatchesForTheRun) {
  DriveGuard g(10);
  EXPECT_FALSE(g.writers(1));
  EXPECT_TRUE(g.writers(2));
  EXPECT_FALSE(g.writers(3));  // latched once
  EXPECT_FALSE(g.torque_allowed());
  EXPECT_FALSE(g.writers(1));
  (void)g.cycle(true, kReset, false);  // a fault reset does not clear it
  (void)g.cycle(true, false, false);
  EXPECT_FALSE(g.torque_allowed());
  EXPECT_TRUE(g.foreign_writer());
}

TEST(DriveGuard, GoesFromFaultThroughSwitchOnDisabledToOperationEnabled) {
  DriveGuard g(1);
  EXPECT_EQ(g.state(), State::kOperationEnabled);
  (void)g.cycle(false, false, false);
  EXPECT_EQ(g.state(), State::kOperationEnabled);  // held
  (void)g.cycle(false, false, false);
  EXPECT_EQ(g.state(), State::kFault);
  (void)g.cycle(true, false, false);
  EXPECT_EQ(g.state(), State::kFault);  // commands back: still latched
  (void)g.cycle(true, kReset, false);
  EXPECT_EQ(g.state(), State::kSwitchOnDisabled);
  (void)g.cycle(true, false, false);
  EXPECT_EQ(g.state(), State::kOperationEnabled);
}

TEST(DriveGuard, EventsCarryTheStreakTheyAreAbout) {
  DriveGuard g(2);
  EXPECT_EQ(g.cycle(false, false, false).missed_streak, 1);
  EXPECT_EQ(g.cycle(false, false, false).missed_streak, 2);
  const auto timeout = g.cycle(false, false, false);
  EXPECT_TRUE(timeout.timed_out);
  EXPECT_EQ(timeout.missed_streak, 3);
  (void)g.cycle(false, false, false);
  const auto back = g.cycle(true, false, false);
  EXPECT_TRUE(back.commands_back);
  EXPECT_EQ(back.missed_streak, 4);  // the streak this command ended
  EXPECT_EQ(g.missed_streak(), 0);
}

TEST(DriveGuard, ACycleAllocatesNothing) {
  DriveGuard g(3);
  const pkm::testing::AllocationScope scope;
  for (int k = 0; k < 1000; ++k) {
    (void)g.cycle(k % 7 != 0, k % 50 == 0, k % 300 == 299);
    (void)g.writers(1);
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

// The texts the process logs and raises, which operators and the process-level tests look for.
TEST(DriveNotices, SayWhatTheDrivesDidInTheOrderTheyDidIt) {
  using pkm::plant_server::DriveEvents;
  using Kind = pkm::plant_server::DriveNotice::Kind;
  EXPECT_TRUE(pkm::plant_server::notices(DriveEvents{}, 5).empty());
  DriveEvents e;
  e.timed_out = true;
  e.missed_streak = 6;
  e.foreign_writer = true;
  e.command_writers = 2;
  const auto v = pkm::plant_server::notices(e, 5);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0].kind, Kind::kCommandTimeout);
  EXPECT_TRUE(v[0].torque_off);
  EXPECT_EQ(v[0].text, "no command for 6 cycles: torque off (drive-side watchdog)");
  EXPECT_EQ(v[0].value, 6.0);
  EXPECT_EQ(v[0].limit, 5.0);
  EXPECT_EQ(v[1].kind, Kind::kForeignWriter);
  EXPECT_EQ(v[1].text, "2 command writers matched (only the supervisor may command): torque off");
  DriveEvents back;
  back.commands_back = back.fault_reset = true;
  back.missed_streak = 40;
  const auto w = pkm::plant_server::notices(back, 5);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_FALSE(w[0].torque_off);
  EXPECT_TRUE(w[0].warning);
  EXPECT_EQ(w[0].text,
            "commands are back after 40 missed cycles: torque stays off until a fault reset");
  EXPECT_FALSE(w[1].warning);
  EXPECT_EQ(w[1].kind, Kind::kFaultReset);
  DriveEvents lost;
  lost.supervisor_lost = true;
  const auto u = pkm::plant_server::notices(lost, 5);
  ASSERT_EQ(u.size(), 1u);
  EXPECT_TRUE(u[0].torque_off);
  EXPECT_NE(u[0].text.find("supervisor lost"), std::string::npos);
}

}  // namespace
