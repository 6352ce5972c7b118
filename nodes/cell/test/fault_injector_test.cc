// FaultInjector: which cycles it alters and how, without DDS.
#include "fault_injector.h"

#include <cmath>

#include <gtest/gtest.h>

#include "pkm/robots/catalogue.h"
#include "pkm/testing/allocation_counter.h"

namespace {

using pkm::cell::FaultInjector;
using Fault = pkm::config::FaultInjection;

Fault fault(Fault::Kind kind, long long at, int cycles, int every, double value) {
  Fault f;
  f.set_kind(kind);
  f.set_at_cycle(at);
  f.set_cycles(cycles);
  f.set_every(every);
  f.set_value(value);
  return f;
}

pkm::msg::Effort answer(long long k) {
  pkm::msg::Effort e;
  e.seq(static_cast<std::uint64_t>(k));
  e.robot_id(42);
  e.actuator_count(3);
  e.tau()[0] = 1.0;
  e.tau()[1] = -2.0;
  e.tau()[2] = 0.5;
  return e;
}

class FaultInjectorTest : public ::testing::Test {
 protected:
  pkm::robots::ParallelRobot delta = pkm::robots::make_robot("delta");
  pkm::robots::Kinematics measured;
};

TEST_F(FaultInjectorTest, TheWindowIsEveryEveryThCycleFromAtCycleOn) {
  const FaultInjector f(fault(Fault::OLD_SEQ, 10, 3, 5, 1), delta);
  for (long long k = 0; k < 40; ++k) EXPECT_EQ(f.applies_at(k), k == 10 || k == 15 || k == 20) << k;
  // Defaults: one cycle.
  const FaultInjector once(fault(Fault::OLD_SEQ, 7, 0, 0, 1), delta);
  for (long long k = 0; k < 20; ++k) EXPECT_EQ(once.applies_at(k), k == 7) << k;
  const FaultInjector none(fault(Fault::NONE, 0, 100, 1, 1), delta);
  EXPECT_FALSE(none.applies_at(5));
}

TEST_F(FaultInjectorTest, EachKindAltersWhatItSays) {
  auto e = answer(100);
  FaultInjector old_seq(fault(Fault::OLD_SEQ, 100, 1, 1, 3), delta);
  ASSERT_TRUE(old_seq.alter(100, measured, e));
  EXPECT_EQ(e.seq(), 97u);
  e = answer(100);
  FaultInjector future(fault(Fault::FUTURE_SEQ, 100, 1, 1, 1e9), delta);
  ASSERT_TRUE(future.alter(100, measured, e));
  EXPECT_EQ(e.seq(), 100u + 1000000000u);
  e = answer(100);
  FaultInjector nan(fault(Fault::NAN_EFFORT, 100, 1, 1, 0), delta);
  ASSERT_TRUE(nan.alter(100, measured, e));
  EXPECT_TRUE(std::isnan(e.tau()[0]));
  e = answer(100);
  FaultInjector scale(fault(Fault::EFFORT_SCALE, 100, 1, 1, 2), delta);
  ASSERT_TRUE(scale.alter(100, measured, e));
  const auto limit = delta.effort_limits();
  EXPECT_EQ(e.tau()[0], 2 * limit[0]);  // signed like Γ
  EXPECT_EQ(e.tau()[1], -2 * limit[1]);
  e = answer(100);
  FaultInjector robot(fault(Fault::WRONG_ROBOT, 100, 1, 1, 0), delta);
  ASSERT_TRUE(robot.alter(100, measured, e));
  EXPECT_EQ(e.robot_id(), 43u);
  e = answer(100);
  FaultInjector size(fault(Fault::WRONG_ROBOT, 100, 1, 1, 6), delta);
  ASSERT_TRUE(size.alter(100, measured, e));
  EXPECT_EQ(e.actuator_count(), 6);
}

TEST_F(FaultInjectorTest, OutsideItsWindowNothingChanges) {
  FaultInjector f(fault(Fault::NAN_EFFORT, 100, 2, 1, 0), delta);
  auto e = answer(99);
  EXPECT_FALSE(f.alter(99, measured, e));
  EXPECT_EQ(e.tau()[0], 1.0);
  e = answer(102);
  EXPECT_FALSE(f.alter(102, measured, e));
  EXPECT_EQ(e.tau()[0], 1.0);
}

TEST_F(FaultInjectorTest, ACorruptStateActsOnTheMeasurementNotTheEffort) {
  FaultInjector f(fault(Fault::CORRUPT_STATE, 50, 10, 1, 0), delta);
  EXPECT_FALSE(f.corrupts_state(49));
  EXPECT_TRUE(f.corrupts_state(50));
  EXPECT_TRUE(f.corrupts_state(59));
  EXPECT_FALSE(f.corrupts_state(60));
  auto e = answer(55);
  EXPECT_FALSE(f.alter(55, measured, e));
  EXPECT_EQ(e.seq(), 55u);
  FaultInjector other(fault(Fault::OLD_SEQ, 50, 10, 1, 1), delta);
  EXPECT_FALSE(other.corrupts_state(55));
}

TEST_F(FaultInjectorTest, AlterAllocatesNothing) {
  FaultInjector f(fault(Fault::EFFORT_SCALE, 0, 1000, 1, 2), delta);
  auto e = answer(0);
  const pkm::testing::AllocationScope scope;
  for (long long k = 0; k < 1000; ++k) (void)f.alter(k, measured, e);
  EXPECT_EQ(scope.allocations(), 0u);
}

}  // namespace
