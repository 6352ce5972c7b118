// The plant's messages to and from the seam's types: only the command answering this state of
// this robot, with its number of actuators, is taken; mode and control bits become the drives'
// enable and fault reset; the state carries the encoders.
#include "plant_messages.h"

#include <array>

#include <gtest/gtest.h>

namespace pkm::plant_server {
namespace {

msg::Command command(std::uint64_t seq, std::uint64_t robot, std::uint16_t n) {
  msg::Command c;
  c.seq(seq);
  c.robot_id(robot);
  c.actuator_count(n);
  return c;
}

TEST(PlantMessages, OnlyTheCommandForThisStateOfThisRobotAnswersIt) {
  EXPECT_TRUE(answers(command(7, 42, 3), 7, 42, 3));
  EXPECT_FALSE(answers(command(6, 42, 3), 7, 42, 3));  // an old state's
  EXPECT_FALSE(answers(command(8, 42, 3), 7, 42, 3));  // a future state's
  EXPECT_FALSE(answers(command(7, 41, 3), 7, 42, 3));  // another robot's
  EXPECT_FALSE(answers(command(7, 42, 4), 7, 42, 3));  // another size
}

TEST(PlantMessages, EveryFieldOfTheTorquePdCommandReachesTheDrives) {
  auto c = command(1, 1, 2);
  const auto v = [](double a) { return std::array<double, 6>{a, a + 0.5, 99, 99, 99, 99}; };
  c.tau(v(1)), c.q_at(v(2)), c.qdot_at(v(3)), c.qd_dot(v(4)), c.qd_ddot(v(5)), c.kp(v(6)),
      c.kd(v(7)), c.tau_min(v(8)), c.tau_max(v(9)), c.horizon_s(0.08), c.qd_delta_h(v(10)),
      c.qd_dot_h(v(11)), c.qd_ddot_h(v(12));
  const auto d = to_drive_command(c, 2).law;
  const sim::TorquePdCommand expected{Eigen::Vector2d(1, 1.5),   Eigen::Vector2d(2, 2.5),
                                      Eigen::Vector2d(3, 3.5),   Eigen::Vector2d(4, 4.5),
                                      Eigen::Vector2d(5, 5.5),   Eigen::Vector2d(6, 6.5),
                                      Eigen::Vector2d(7, 7.5),   Eigen::Vector2d(8, 8.5),
                                      Eigen::Vector2d(9, 9.5),   0.08,
                                      Eigen::Vector2d(10, 10.5), Eigen::Vector2d(11, 11.5),
                                      Eigen::Vector2d(12, 12.5)};
  EXPECT_EQ(d.tau, expected.tau);
  EXPECT_EQ(d.q_at, expected.q_at);
  EXPECT_EQ(d.q_dot_at, expected.q_dot_at);
  EXPECT_EQ(d.qd_dot, expected.qd_dot);
  EXPECT_EQ(d.qd_ddot, expected.qd_ddot);
  EXPECT_EQ(d.kp, expected.kp);
  EXPECT_EQ(d.kd, expected.kd);
  EXPECT_EQ(d.tau_min, expected.tau_min);
  EXPECT_EQ(d.tau_max, expected.tau_max);
  EXPECT_EQ(d.horizon_s, expected.horizon_s);
  EXPECT_EQ(d.qd_delta_h, expected.qd_delta_h);
  EXPECT_EQ(d.qd_dot_h, expected.qd_dot_h);
  EXPECT_EQ(d.qd_ddot_h, expected.qd_ddot_h);
}

TEST(PlantMessages, ModeAndControlBitsBecomeEnableAndFaultReset) {
  auto c = command(1, 1, 3);
  c.tau(std::array<double, 6>{1.5, -2.5, 3.5, 99, 99, 99});
  c.mode(msg::MODE_RUN);
  auto d = to_drive_command(c, 3);
  EXPECT_TRUE(d.enable);
  EXPECT_FALSE(d.fault_reset);
  ASSERT_EQ(d.law.tau.size(), 3);
  EXPECT_EQ(d.law.tau[1], -2.5);
  EXPECT_FALSE(d.saturated);
  c.control(msg::COMMAND_CONTROL_SATURATED);
  EXPECT_TRUE(to_drive_command(c, 3).saturated);
  c.control(0);
  c.mode(msg::MODE_HOLD);
  EXPECT_FALSE(to_drive_command(c, 3).enable);
  c.mode(msg::MODE_TORQUE_OFF);
  c.control(msg::COMMAND_CONTROL_FAULT_RESET);
  d = to_drive_command(c, 3);
  EXPECT_FALSE(d.enable);
  EXPECT_TRUE(d.fault_reset);
}

TEST(PlantMessages, TheStateCarriesTheEncodersAndTheStatusWord) {
  auto st = make_state(42, 3, 3, kStatusSimulated | kStatusBrakesOn);
  EXPECT_EQ(st.flags(), msg::STATE_FLAG_SIMULATED | msg::STATE_FLAG_BRAKES_ON);
  Encoders e{JointVector::Constant(3, 0.5), JointVector::Constant(3, -1.0),
             PoseVector::Constant(3, 0.25)};
  to_state(9, 0.009, e, st);
  EXPECT_EQ(st.seq(), 9u);
  EXPECT_EQ(st.sim_time_s(), 0.009);
  EXPECT_EQ(st.robot_id(), 42u);
  EXPECT_EQ(st.q()[2], 0.5);
  EXPECT_EQ(st.qdot()[0], -1.0);
  EXPECT_EQ(st.x()[1], 0.25);
  EXPECT_EQ(st.q()[3], 0.0);  // beyond n: untouched
}

TEST(PlantMessages, EachTorqueOffNoticeHasItsEventReason) {
  using K = DriveNotice::Kind;
  EXPECT_EQ(reason_of(K::kSupervisorLost), msg::REASON_LIVELINESS_LOST);
  EXPECT_EQ(reason_of(K::kCommandTimeout), msg::REASON_COMMAND_TIMEOUT);
  EXPECT_EQ(reason_of(K::kForeignWriter), msg::REASON_INTERNAL_ERROR);
}

TEST(PlantMessages, TheResultCarriesEveryTotal) {
  RunTotals t;
  t.samples = 3001;
  t.rmse_translation_mm = 0.15403;
  t.rmse_rotation_deg = 0.25;
  t.rmse_joint = 1e-4;
  t.missed_commands = 12;
  t.clock_slips = 3;
  t.slipped_ms = 41.5;
  t.fault = true;
  const msg::RunResult r = to_result(t, 42, 123456789);
  EXPECT_EQ(r.robot_id(), 42u);
  EXPECT_EQ(r.stamp_ns(), 123456789);
  EXPECT_EQ(r.samples(), 3001);
  EXPECT_EQ(r.rmse_translation_mm(), 0.15403);  // bit for bit: compared with in-process runs
  EXPECT_EQ(r.rmse_rotation_deg(), 0.25);
  EXPECT_EQ(r.rmse_joint(), 1e-4);
  EXPECT_EQ(r.missed_commands(), 12);
  EXPECT_EQ(r.clock_slips(), 3);
  EXPECT_EQ(r.slipped_ms(), 41.5);
  EXPECT_TRUE(r.fault());
}

msg::NodeStatus status_of(const std::string& node, msg::NodeState state) {
  msg::NodeStatus s;
  s.node(node);
  s.state(state);
  return s;
}

TEST(StartGate, OpensOnceTheSupervisorAndEveryControllerAreReadyAndSaysWhoItWaitsFor) {
  StartGate gate("supervisor", {"ctrl.rise", "ctrl.arise"});
  EXPECT_FALSE(gate.open());
  EXPECT_EQ(gate.waiting_for(),
            "supervisor 'supervisor', controller 'ctrl.rise', controller 'ctrl.arise'");
  gate.on_status(status_of("supervisor", msg::NODE_READY));
  gate.on_status(status_of("ctrl.rise", msg::NODE_STARTING));  // still taking its setpoints
  gate.on_status(status_of("logger", msg::NODE_RUNNING));      // not waited for
  EXPECT_EQ(gate.waiting_for(), "controller 'ctrl.rise', controller 'ctrl.arise'");
  gate.on_status(status_of("ctrl.rise", msg::NODE_READY));
  gate.on_status(status_of("ctrl.arise", msg::NODE_RUNNING));
  EXPECT_TRUE(gate.open());
  EXPECT_EQ(gate.waiting_for(), "");
  gate.on_status(status_of("supervisor", msg::NODE_FAULT));  // no start into a fault
  EXPECT_FALSE(gate.open());
}

// With a logger in the graph, the run also waits until it records (running: its readers matched
// the loop's writers), so that the recording starts at cycle 0.
TEST(StartGate, WaitsForEveryLoggerToRecord) {
  StartGate gate("supervisor", {"ctrl"}, {"logger"});
  gate.on_status(status_of("supervisor", msg::NODE_READY));
  gate.on_status(status_of("ctrl", msg::NODE_STANDBY));  // a standby is in the loop
  EXPECT_EQ(gate.waiting_for(), "logger 'logger'");
  gate.on_status(status_of("logger", msg::NODE_STARTING));  // still matching the writers
  EXPECT_FALSE(gate.open());
  gate.on_status(status_of("logger", msg::NODE_RUNNING));
  EXPECT_TRUE(gate.open());
}

}  // namespace
}  // namespace pkm::plant_server
