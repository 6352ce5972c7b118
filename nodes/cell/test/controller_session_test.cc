// The controller node's message handling without DDS (ControllerSession): it answers each new
// state of its robot once and a re-sent one again without recomputing, refuses another robot's,
// reports starting → ready → running or standby as the supervisor announces, dies unanswered on
// an injected CRASH, and ends with the run, or when the plant has been silent for 5 s.
#include "controller_session.h"

#include <gtest/gtest.h>
#include <spdlog/sinks/null_sink.h>

#include "pkm/controllers/registry.h"
#include "pkm/references/joint_reference.h"
#include "pkm/robots/catalogue.h"
#include "pkm/trajectory/builtin.h"

namespace pkm::cell {
namespace {

using Action = ControllerSession::Action;
constexpr std::uint64_t kRobot = 42;
constexpr int kSamples = 1200;  // more than the setpoint window (1000): ready needs the window
constexpr double kDt = 1e-3;

struct Rig {
  robots::ParallelRobot robot = robots::make_robot("delta");
  std::shared_ptr<spdlog::logger> log =
      std::make_shared<spdlog::logger>("test", std::make_shared<spdlog::sinks::null_sink_mt>());
  std::unique_ptr<trajectory::Trajectory> traj = trajectory::make_builtin("delta_pick_and_place");
  ControllerSession session;

  explicit Rig(const config::FaultInjection& inject = {}, bool active = true)
      : session(controllers::make_controller(
                    "rise", robot,
                    {{"alpha1", {40.0}}, {"ks", {2.0}}, {"alpha2", {10.0}}, {"beta", {0.1}}}),
                kDt, sim::SensorActuatorRealism{}, inject,
                {"c0", "delta", kRobot, kSamples, active}, *log) {}

  void setpoints(int count, std::uint64_t robot_id = kRobot) {
    int foreign = 0;
    for (int k = 0; k < count; ++k) {
      const auto s = traj->sample(k * kDt);
      msg::Setpoint sp;
      sp.index(static_cast<std::uint64_t>(k));
      sp.robot_id(robot_id);
      sp.time_s(s.time_s);
      for (int a = 0; a < 4; ++a) sp.xd()[a] = s.position[a];
      foreign += !session.setpoints().add(sp);
    }
    session.setpoints_of_another_robot(foreign);
  }
  msg::JointState state(long long k, std::uint64_t robot_id = kRobot) const {
    references::JointReference ref;
    robots::Kinematics kin;
    EXPECT_EQ(references::joint_reference(robot, traj->sample(k * kDt), ref, kin),
              robots::GeometryStatus::kOk);
    msg::JointState st;
    st.seq(static_cast<std::uint64_t>(k));
    st.robot_id(robot_id);
    st.actuator_count(3);
    st.flags(msg::STATE_FLAG_TORQUE_ON);
    for (int i = 0; i < 3; ++i) st.q()[i] = ref.q[i] + 1e-3;
    return st;
  }
};

const auto t0 = ControllerSession::Clock::time_point{} + std::chrono::hours(1);

TEST(ControllerSession, AnswersEachNewStateOnceAndAReSentOneAgainWithoutRecomputing) {
  Rig rig;
  rig.setpoints(kSamples);
  for (long long k = 0; k < 5; ++k) {
    rig.session.on_state(rig.state(k), t0);
    ASSERT_EQ(rig.session.answer(), Action::kNew) << k;
    EXPECT_EQ(rig.session.sent().seq(), static_cast<std::uint64_t>(k));
    EXPECT_EQ(std::string(rig.session.sent().controller_id().c_str()), "c0");
    EXPECT_EQ(rig.session.sent().robot_id(), kRobot);
    EXPECT_TRUE(rig.session.sent().ready());
  }
  EXPECT_EQ(rig.session.answer(), Action::kNone);  // nothing new
  const msg::Effort before = rig.session.effort();
  rig.session.on_state(rig.state(4), t0);  // the plant re-sent state 4
  EXPECT_EQ(rig.session.answer(), Action::kRepeat);
  EXPECT_EQ(rig.session.effort().stamp_ns(), before.stamp_ns());  // not recomputed
  rig.session.on_state(rig.state(2), t0);                         // an old one: never answered
  EXPECT_EQ(rig.session.answer(), Action::kNone);
  EXPECT_EQ(rig.session.last_seq(), 4);
}

TEST(ControllerSession, NeverAnswersAnotherRobotNorAStateWithoutItsSetpoint) {
  Rig rig;
  rig.setpoints(10, kRobot + 1);  // another robot's trajectory: refused
  rig.session.on_state(rig.state(0), t0);
  EXPECT_EQ(rig.session.answer(), Action::kNone);  // no setpoint: an underrun
  EXPECT_EQ(rig.session.underruns(), 1);
  rig.setpoints(10);
  rig.session.on_state(rig.state(1, kRobot + 1), t0);  // another robot's plant
  rig.session.on_state(rig.state(0), t0);
  ASSERT_EQ(rig.session.answer(), Action::kNew);
  EXPECT_EQ(rig.session.sent().seq(), 0u);
  rig.session.on_state(rig.state(1, kRobot + 1), t0);
  EXPECT_EQ(rig.session.answer(), Action::kNone);
}

TEST(ControllerSession, ReportsReadyWithItsWindowThenRunningOrStandbyAsAnnounced) {
  Rig rig({}, /*active=*/false);
  EXPECT_FALSE(rig.session.progress(msg::NODE_STARTING));
  rig.setpoints(999);
  EXPECT_FALSE(rig.session.progress(msg::NODE_STARTING)) << "not the whole window yet";
  rig.setpoints(kSamples);
  auto p = rig.session.progress(msg::NODE_STARTING);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->first, msg::NODE_READY);
  EXPECT_FALSE(rig.session.progress(msg::NODE_READY)) << "ready until its first answer";
  rig.session.on_state(rig.state(0), t0);
  ASSERT_EQ(rig.session.answer(), Action::kNew);
  p = rig.session.progress(msg::NODE_READY);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->first, msg::NODE_STANDBY);
  EXPECT_NE(p->second.find("standby"), std::string::npos);
  msg::ActiveController a;
  a.robot_id(kRobot + 1);  // for another robot: ignored
  a.controller_id("c0");
  rig.session.on_active(a);
  EXPECT_FALSE(rig.session.active());
  a.robot_id(kRobot);
  a.reason(msg::REASON_FAILOVER);
  rig.session.on_active(a);
  EXPECT_TRUE(rig.session.active());
  p = rig.session.progress(msg::NODE_STANDBY);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->first, msg::NODE_RUNNING);
  EXPECT_FALSE(rig.session.progress(msg::NODE_RUNNING));
  a.controller_id("other");
  rig.session.on_active(a);
  EXPECT_FALSE(rig.session.active());
}

TEST(ControllerSession, AnInjectedCrashLeavesItsStateUnanswered) {
  config::FaultInjection crash;
  crash.set_kind(config::FaultInjection::CRASH);
  crash.set_at_cycle(3);
  Rig rig(crash);
  rig.setpoints(kSamples);
  for (long long k = 0; k < 3; ++k) {
    rig.session.on_state(rig.state(k), t0);
    ASSERT_EQ(rig.session.answer(), Action::kNew);
  }
  rig.session.on_state(rig.state(3), t0);
  EXPECT_EQ(rig.session.answer(), Action::kCrash);
  EXPECT_EQ(rig.session.last_seq(), 2);
}

// An injected STALL: the state at_cycle is answered `value` seconds late (the thread off its
// CPU), and answered all the same.
TEST(ControllerSession, AnInjectedStallAnswersItsStateThatMuchLater) {
  config::FaultInjection stall;
  stall.set_kind(config::FaultInjection::STALL);
  stall.set_at_cycle(2);
  stall.set_value(0.03);
  Rig rig(stall);
  rig.setpoints(kSamples);
  for (long long k = 0; k < 4; ++k) {
    rig.session.on_state(rig.state(k), t0);
    const auto before = std::chrono::steady_clock::now();
    ASSERT_EQ(rig.session.answer(), Action::kNew);
    const double took =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - before).count();
    if (k == 2) {
      EXPECT_GE(took, 0.03);
    }
    EXPECT_EQ(rig.session.last_seq(), k);
  }
}

TEST(ControllerSession, EndsWithTheRunOrWhenThePlantIsSilentForFiveSeconds) {
  Rig rig;
  rig.setpoints(kSamples);
  EXPECT_FALSE(rig.session.finished(t0 + std::chrono::hours(1))) << "no state ever: waits";
  rig.session.on_state(rig.state(0), t0);
  ASSERT_EQ(rig.session.answer(), Action::kNew);
  EXPECT_FALSE(rig.session.finished(t0 + std::chrono::seconds(4)));
  EXPECT_TRUE(rig.session.finished(t0 + std::chrono::seconds(6)));  // the plant is gone
  Rig done;
  done.session.on_state(done.state(0), t0);
  msg::JointState end = done.state(0);
  end.seq(kSamples);  // the plant's end-of-run state
  done.session.on_state(end, t0);
  EXPECT_TRUE(done.session.finished(t0));
}

}  // namespace
}  // namespace pkm::cell
