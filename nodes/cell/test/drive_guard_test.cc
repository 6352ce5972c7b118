// DriveGuard: the drives' watchdog latches until a fault reset; a second command writer latches
// for the run.
#include "drive_guard.h"

#include <pkm/msg/pkm_msgs.h>

#include <gtest/gtest.h>

namespace {

using pkm::cell::DriveGuard;
constexpr std::uint16_t kReset = pkm::msg::COMMAND_CONTROL_FAULT_RESET;

TEST(DriveGuard, ACommandIsHeldForHoldCyclesThenTorqueIsOffOnce) {
  DriveGuard g(3);
  EXPECT_FALSE(g.realtime_cycle(true, 0, false).timed_out);
  for (int k = 1; k <= 3; ++k) {
    EXPECT_FALSE(g.realtime_cycle(false, 0, false).timed_out) << k;
    EXPECT_TRUE(g.torque_allowed()) << k;  // the last command held
  }
  EXPECT_TRUE(g.realtime_cycle(false, 0, false).timed_out);  // the 4th missed: the event
  EXPECT_FALSE(g.torque_allowed());
  EXPECT_TRUE(g.drive_fault());
  EXPECT_FALSE(g.realtime_cycle(false, 0, false).timed_out);  // raised once
}

TEST(DriveGuard, TorqueDoesNotComeBackWithTheCommandsButAfterAFaultReset) {
  DriveGuard g(2);
  for (int k = 0; k < 3; ++k) (void)g.realtime_cycle(false, 0, false);
  ASSERT_TRUE(g.drive_fault());
  const auto back = g.realtime_cycle(true, 0, false);
  EXPECT_TRUE(back.commands_back);
  EXPECT_FALSE(g.torque_allowed());
  for (int k = 0; k < 100; ++k) {
    (void)g.realtime_cycle(true, 0, false);
    ASSERT_FALSE(g.torque_allowed()) << k;
  }
  const auto reset = g.realtime_cycle(true, kReset, false);
  EXPECT_TRUE(reset.fault_reset);
  EXPECT_FALSE(g.drive_fault());
  EXPECT_FALSE(g.torque_allowed());  // the reset command itself: no torque
  (void)g.realtime_cycle(true, 0, false);
  EXPECT_TRUE(g.torque_allowed());
}

TEST(DriveGuard, AResetWithoutAFaultChangesNothing) {
  DriveGuard g(2);
  const auto c = g.realtime_cycle(true, kReset, false);
  EXPECT_FALSE(c.fault_reset);
  EXPECT_TRUE(g.torque_allowed());
}

TEST(DriveGuard, ALostSupervisorIsTorqueOffAtOnceAndLatches) {
  DriveGuard g(100);
  const auto c = g.realtime_cycle(false, 0, true);
  EXPECT_TRUE(c.supervisor_lost);
  EXPECT_FALSE(g.torque_allowed());
  EXPECT_FALSE(g.realtime_cycle(false, 0, true).supervisor_lost);  // raised once
  (void)g.realtime_cycle(true, 0, false);
  EXPECT_FALSE(g.torque_allowed());  // latched
  (void)g.realtime_cycle(true, kReset, false);
  (void)g.realtime_cycle(true, 0, false);
  EXPECT_TRUE(g.torque_allowed());
}

TEST(DriveGuard, ASecondCommandWriterLatchesForTheRun) {
  DriveGuard g(10);
  EXPECT_FALSE(g.writers(1));
  EXPECT_TRUE(g.writers(2));
  EXPECT_FALSE(g.writers(3));  // latched once
  EXPECT_FALSE(g.torque_allowed());
  EXPECT_FALSE(g.writers(1));
  (void)g.realtime_cycle(true, kReset, false);  // a fault reset does not clear it
  (void)g.realtime_cycle(true, 0, false);
  EXPECT_FALSE(g.torque_allowed());
  EXPECT_TRUE(g.foreign_writer());
}

}  // namespace
