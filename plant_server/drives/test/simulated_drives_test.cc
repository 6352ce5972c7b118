// The simulated drives, driven through the drive-bridge seam as plant_server drives them: torque
// off engages the brakes and holds the platform, efforts are saturated at the actuators'
// limits, the watchdog's fault latches until a fault reset, a foreign writer latches torque off.
#include "pkm/plant_server/simulated_drives.h"

#include <memory>

#include <gtest/gtest.h>

#include "pkm/robots/catalogue.h"
#include "pkm/testing/allocation_counter.h"

namespace pkm::plant_server {
namespace {

constexpr int kHold = 3;

class SimulatedDrivesTest : public ::testing::Test {
 protected:
  SimulatedDrivesTest() {
    const auto robot = robots::make_robot("delta");
    dt = 1.0 / robot.description().control_rate_hz;
    sim_ = std::make_unique<SimulatedDrives>(
        sim::PlantSide(robots::PlantDynamics(robot, robot.nominal_parameters(), {}), {}, {},
                       robot.home_pose(), dt),
        kHold);
    limits = robot.effort_limits();
    small = 0.1 * limits;
  }
  DriveBridge& drives() { return *sim_; }
  /// One cycle as the process runs it: read, the command (or none), write.
  const AppliedEffort& cycle(const DriveCommand* command) {
    EXPECT_EQ(drives().read_encoders(k * dt, encoders), ReadStatus::kOk) << "cycle " << k;
    last_events = command ? drives().command(*command) : drives().no_command(false);
    (void)drives().command_writers(1);
    ++k;
    return drives().write_efforts();
  }
  bool status(std::uint32_t bit) const { return (sim_->status_word() & bit) != 0; }

  std::unique_ptr<SimulatedDrives> sim_;
  double dt = 0;
  long long k = 0;
  JointVector limits, small;
  Encoders encoders;
  DriveEvents last_events;
};

TEST_F(SimulatedDrivesTest, TorqueOffEngagesTheBrakesAndHoldsThePlatform) {
  const DriveCommand on = DriveCommand::torque(true, false, JointVector::Zero(3));
  for (int i = 0; i < 20; ++i) (void)cycle(&on);
  EXPECT_TRUE(status(kStatusTorqueOn));
  EXPECT_FALSE(status(kStatusBrakesOn));
  ASSERT_GT(sim_->plant().state().X_dot.norm(), 0.0) << "no effort: falling under gravity";
  const DriveCommand off =
      DriveCommand::torque(false, false, small);  // disabled: its efforts are not applied
  const auto& out = cycle(&off);
  EXPECT_EQ(out.applied, JointVector::Zero(3));
  EXPECT_EQ(out.commanded, JointVector::Zero(3));
  EXPECT_TRUE(status(kStatusBrakesOn));
  EXPECT_FALSE(status(kStatusTorqueOn));
  const PoseVector held = encoders.X;
  for (int i = 0; i < 50; ++i) (void)cycle(&off);
  EXPECT_EQ(encoders.X, held);
  EXPECT_EQ(encoders.q_dot.norm(), 0.0);
  // Still braked while no command comes (the last one is held: torque off)
  for (int i = 0; i < kHold; ++i) (void)cycle(nullptr);
  EXPECT_TRUE(status(kStatusBrakesOn));
  EXPECT_TRUE(status(kStatusCommandHeld));
  EXPECT_EQ(encoders.X, held);
}

TEST_F(SimulatedDrivesTest, EffortsAreSaturatedAtTheActuatorLimits) {
  JointVector beyond = 3.0 * limits;
  beyond[1] = -beyond[1];
  const DriveCommand too_much = DriveCommand::torque(true, false, beyond);
  const auto& out = cycle(&too_much);
  EXPECT_TRUE(out.clipped);
  EXPECT_EQ(out.commanded, beyond);  // as commanded; the drives clip
  EXPECT_EQ(out.applied[0], limits[0]);
  EXPECT_EQ(out.applied[1], -limits[1]);
  EXPECT_EQ(out.applied[2], limits[2]);
  const DriveCommand within = DriveCommand::torque(true, false, small);
  const auto& again = cycle(&within);
  EXPECT_FALSE(again.clipped);
  EXPECT_EQ(again.applied, small);
}

TEST_F(SimulatedDrivesTest, TheWatchdogLatchesTorqueOffUntilAFaultReset) {
  const DriveCommand run = DriveCommand::torque(true, false, small);
  EXPECT_EQ(cycle(&run).applied, small);
  for (int i = 1; i <= kHold; ++i) {
    EXPECT_EQ(cycle(nullptr).applied, small) << "held " << i;
    EXPECT_TRUE(status(kStatusCommandHeld));
    EXPECT_TRUE(status(kStatusTorqueOn));
  }
  EXPECT_EQ(cycle(nullptr).applied, JointVector::Zero(3));
  EXPECT_TRUE(last_events.timed_out);
  EXPECT_TRUE(status(kStatusDriveFault));
  EXPECT_TRUE(status(kStatusBrakesOn));
  for (int i = 0; i < 10; ++i) {  // commands back: no torque
    EXPECT_EQ(cycle(&run).applied, JointVector::Zero(3));
    EXPECT_TRUE(status(kStatusDriveFault));
    EXPECT_FALSE(status(kStatusCommandHeld));
  }
  const DriveCommand reset = DriveCommand::torque(true, true, small);
  EXPECT_EQ(cycle(&reset).applied, JointVector::Zero(3));  // the reset's own cycle
  EXPECT_TRUE(last_events.fault_reset);
  EXPECT_FALSE(status(kStatusDriveFault));
  EXPECT_EQ(cycle(&run).applied, small);
  EXPECT_TRUE(status(kStatusTorqueOn));
}

TEST_F(SimulatedDrivesTest, ALostSupervisorIsTorqueOffAtOnce) {
  const DriveCommand run = DriveCommand::torque(true, false, small);
  (void)cycle(&run);
  ASSERT_EQ(drives().read_encoders(k * dt, encoders), ReadStatus::kOk);
  EXPECT_TRUE(drives().no_command(/*supervisor_lost=*/true).supervisor_lost);
  EXPECT_EQ(drives().write_efforts().applied, JointVector::Zero(3));
  EXPECT_TRUE(status(kStatusDriveFault));
}

TEST_F(SimulatedDrivesTest, ASecondCommandWriterLatchesTorqueOffForTheRun) {
  const DriveCommand run = DriveCommand::torque(true, false, small);
  (void)cycle(&run);
  ASSERT_EQ(drives().read_encoders(k * dt, encoders), ReadStatus::kOk);
  (void)drives().command(run);
  EXPECT_TRUE(drives().command_writers(2));
  EXPECT_EQ(drives().write_efforts().applied, JointVector::Zero(3));
  EXPECT_TRUE(status(kStatusBrakesOn));
  const DriveCommand reset = DriveCommand::torque(true, true, small);
  (void)cycle(&reset);  // one writer again, a fault reset: still off
  EXPECT_EQ(cycle(&run).applied, JointVector::Zero(3));
  EXPECT_TRUE(status(kStatusBrakesOn));
}

TEST_F(SimulatedDrivesTest, ThePlantMovesOnlyBetweenAWriteAndTheNextRead) {
  const DriveCommand on = DriveCommand::torque(true, false, JointVector::Zero(3));
  for (int i = 0; i < 5; ++i) (void)cycle(&on);
  ASSERT_EQ(drives().read_encoders(k * dt, encoders), ReadStatus::kOk);
  const PoseVector X = encoders.X;
  ASSERT_EQ(drives().read_encoders(k * dt, encoders), ReadStatus::kOk);  // no write between
  EXPECT_EQ(encoders.X, X);
  (void)drives().command(on);
  (void)drives().write_efforts();
  ASSERT_EQ(drives().read_encoders((k + 1) * dt, encoders), ReadStatus::kOk);
  EXPECT_NE(encoders.X, X);  // falling under gravity
}

TEST_F(SimulatedDrivesTest, ACycleAllocatesNothing) {
  const DriveCommand run = DriveCommand::torque(true, false, small),
                     reset = DriveCommand::torque(true, true, small);
  (void)cycle(&run);
  const testing::AllocationScope scope;
  for (int i = 0; i < 60; ++i) (void)cycle(i % 20 < 5 ? nullptr : i % 20 == 10 ? &reset : &run);
  EXPECT_EQ(scope.allocations(), 0u);
}

// The torque + PD command over a miss: the drives run the held command's law on each cycle's
// fresh encoders at its growing age (the reference extrapolated along q̇_d), a late command at
// the age it came with; the status word says held only when no command came.
TEST_F(SimulatedDrivesTest, AHeldOrLateCommandRunsItsLawOnTheDrivesOwnMeasurement) {
  ASSERT_EQ(drives().read_encoders(0.0, encoders), ReadStatus::kOk);
  DriveCommand pd = DriveCommand::torque(true, false, small);
  pd.law.q_at = encoders.q;
  pd.law.q_dot_at = encoders.q_dot;
  pd.law.qd_dot = JointVector::Constant(3, 0.5);  // rad/s
  pd.law.kp = JointVector::Constant(3, 200.0);
  pd.law.tau_min = -limits;
  pd.law.tau_max = limits;
  last_events = drives().command(pd);
  const JointVector fresh = drives().write_efforts().commanded;
  EXPECT_EQ(fresh, small);  // fresh, on the measurement it answers: its effort exactly
  EXPECT_FALSE(status(kStatusCommandHeld));
  // Held for two cycles: Γ = τ + Kp (q̇_d a − (q − q_at)) on the encoders of that cycle.
  for (int age = 1; age <= 2; ++age) {
    ASSERT_EQ(drives().read_encoders(age * dt, encoders), ReadStatus::kOk);
    last_events = drives().no_command(false);
    const JointVector expected =
        small + pd.law.kp.cwiseProduct(pd.law.qd_dot * (age * dt) - (encoders.q - pd.law.q_at));
    EXPECT_LT((drives().write_efforts().commanded - expected).norm(), 1e-12) << age;
    EXPECT_TRUE(status(kStatusCommandHeld));
  }
  // A late command (age 4 when it comes) is not a held one.
  ASSERT_EQ(drives().read_encoders(3 * dt, encoders), ReadStatus::kOk);
  pd.age = 4;
  last_events = drives().command(pd);
  EXPECT_EQ(last_events.missed_streak, 2);
  const JointVector expected =
      small + pd.law.kp.cwiseProduct(pd.law.qd_dot * (4 * dt) - (encoders.q - pd.law.q_at));
  EXPECT_LT((drives().write_efforts().commanded - expected).norm(), 1e-12);
  EXPECT_FALSE(status(kStatusCommandHeld));
}

}  // namespace
}  // namespace pkm::plant_server
