// The supervisor core's parts, each alone (supervisor_core_test.cc tests them together through
// the core; the fuzz holds the whole to its promises).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "supervisor_core_harness.h"

namespace pkm::supervisor {
namespace {

using testing::CoreRig;
using testing::kRobotId;

// The parts the core builds, built the same way (in the order they depend on one another).
struct Parts {
  explicit Parts(CoreRig& rig)
      : config(rig.config),
        checker(rig.robot, config.limits, config.dt),
        states(config, rig.n, rig.robot.num_dof()),
        events(rig.out, states),
        records(rig.out, states, clock, counts),
        resumption(config, rig.out, events),
        watchdog(config),
        controllers(config, states, resumption, events),
        commands(config, rig.n, checker, rig.out, states, resumption, clock),
        stops(rig.robot, config,
              {states, commands, checker, events, resumption, watchdog, rig.out}),
        arbiter(config, rig.n, {states, commands, resumption, stops, checker, records, counts}),
        gate(config, controllers, states, events, records, counts) {}
  SupervisorConfig config;
  SupervisorClock clock;
  SupervisorCounts counts;
  LimitChecker checker;
  PlantStates states;
  EventRaiser events;
  RejectionRecorder records;
  Resumption resumption;
  ControllerWatchdog watchdog;
  ControllerSet controllers;
  DriveCommands commands;
  StopMachine stops;
  EffortArbiter arbiter;
  WriterGate gate;
};

// The plant's states up to k, one per cycle at its time (realtime judges a seq by the clock).
void states_to(Parts& p, const CoreRig& rig, long long k) {
  for (long long i = p.states.have() ? p.states.seq() + 1 : 0; i <= k; ++i)
    ASSERT_EQ(p.states.arrive(rig.state(i), rig.now(i), i - 1), PlantStates::Arrival::kNew) << i;
}

TEST(PlantStates, ANewStateIsNewOnceAReSendIsRepeatedAndAnOlderOneLate) {
  CoreRig rig;
  PlantStates states(rig.config, rig.n, rig.robot.num_dof());
  EXPECT_FALSE(states.have());
  EXPECT_EQ(states.arrive(rig.state(0), rig.now(0), -1), PlantStates::Arrival::kNew);
  EXPECT_TRUE(states.take_flags().new_state);
  EXPECT_FALSE(states.take_flags().new_state) << "taken once";
  EXPECT_EQ(states.arrive(rig.state(1), rig.now(1), 0), PlantStates::Arrival::kNew);
  EXPECT_EQ(states.arrive(rig.state(1), rig.now(1), 0), PlantStates::Arrival::kRepeated);
  EXPECT_EQ(states.arrive(rig.state(0), rig.now(1), 0), PlantStates::Arrival::kLate);
  const auto flags = states.take_flags();
  EXPECT_TRUE(flags.new_state && flags.repeated);
  EXPECT_EQ(states.seq(), 1);
  msg::JointState other = rig.state(2);
  other.robot_id(kRobotId + 1);
  EXPECT_EQ(states.arrive(other, rig.now(2), 1), PlantStates::Arrival::kOtherRobot);
  EXPECT_EQ(states.seq(), 1);
}

TEST(PlantStates, AStateBeyondTheLockstepHandshakeOrTheRunIsRefused) {
  CoreRig rig;
  rig.config.samples = 100;
  PlantStates states(rig.config, rig.n, rig.robot.num_dof());
  // Lockstep: the plant sends k + 1 once command k arrived; a genuine state leads by ≤ kMaxLead.
  EXPECT_EQ(states.arrive(rig.state(1 + PlantStates::kMaxLead + 1), rig.now(0), 0),
            PlantStates::Arrival::kFuture);
  EXPECT_EQ(states.arrive(rig.state(1 + PlantStates::kMaxLead), rig.now(0), 0),
            PlantStates::Arrival::kNew);
  EXPECT_EQ(states.arrive(rig.state(101), rig.now(0), 200), PlantStates::Arrival::kFuture);
  EXPECT_EQ(states.arrive(rig.state(100), rig.now(0), 0), PlantStates::Arrival::kNew)
      << "the end-of-run notice";
  EXPECT_TRUE(states.done());
}

TEST(PlantStates, ALateEffortsStatesAreKeptWithinItsBound) {
  CoreRig rig(/*realtime=*/true);
  rig.config.late_effort_cycles = 2;
  PlantStates states(rig.config, rig.n, rig.robot.num_dof());
  for (long long k = 0; k <= 4; ++k)
    ASSERT_EQ(states.arrive(rig.state(k), rig.now(k), k - 1), PlantStates::Arrival::kNew);
  EXPECT_NE(states.recent(4), nullptr);
  ASSERT_NE(states.recent(2), nullptr);
  EXPECT_EQ(states.recent(2)->stamp_ns, rig.state(2).stamp_ns());
  EXPECT_EQ(states.recent(1), nullptr) << "older than late_effort_cycles";
  msg::Effort late = rig.effort("a", 3, 0.0);
  EXPECT_EQ(states.answered_by(&late), states.recent(3));
  late.seq(4);
  EXPECT_EQ(states.answered_by(&late), nullptr) << "the newest: answered by the state itself";
}

TEST(ControllerSet, UnknownControllersAreRefusedByName) {
  CoreRig rig;
  rig.config.active = "z";
  PlantStates states(rig.config, rig.n, rig.robot.num_dof());
  EventRaiser events(rig.out, states);
  Resumption resumption(rig.config, rig.out, events);
  EXPECT_THROW(ControllerSet(rig.config, states, resumption, events), std::invalid_argument);
  rig.config.active = "a";
  rig.config.failover = {"z"};
  try {
    ControllerSet set(rig.config, states, resumption, events);
    ADD_FAILURE() << "an unknown standby was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "failover: no controller 'z'");
  }
}

// Issue 30: the known-good law active at the start, listed as the failover, is no standby while
// it drives, and the standby to fall back on once a law under trial (b) is swapped in.
TEST(ControllerSet, TheFirstActiveControllerListedIsTheFailoverOnceAnotherDrives) {
  CoreRig rig(/*realtime=*/true);
  rig.config.controllers = {"a", "b"};
  rig.config.failover = {"a"};
  Parts p(rig);
  states_to(p, rig, 10);
  const int a = p.controllers.index("a"), b = p.controllers.index("b");
  p.controllers.keep_newest(a, rig.effort("a", 10, 1.0));
  p.controllers.keep_newest(b, rig.effort("b", 10, 1.0));
  EXPECT_EQ(p.controllers.healthy_standby(), -1) << "a drives: it is nobody's standby";
  p.controllers.make_active(b, 10, msg::REASON_SWAP);
  EXPECT_EQ(p.controllers.healthy_standby(), a);
}

TEST(ControllerSet, AHealthyStandbyAnswersRecentlyOnTheReferenceWithFiniteEfforts) {
  CoreRig rig(/*realtime=*/true);
  rig.config.controllers = {"a", "b"};
  rig.config.failover = {"b"};
  Parts p(rig);
  states_to(p, rig, 10);
  const int b = p.controllers.index("b");
  EXPECT_EQ(p.controllers.healthy_standby(), -1) << "b has not answered";
  EXPECT_STREQ(p.controllers.swap_refusal(b), "sends no recent efforts (is it running?)");
  EXPECT_FALSE(p.controllers.keep_newest(b, rig.effort("b", 10, 1.0)));
  EXPECT_TRUE(p.controllers.keep_newest(b, rig.effort("b", 10, 1.0))) << "the same answer again";
  EXPECT_EQ(p.controllers.healthy_standby(), b);
  EXPECT_EQ(p.controllers.swap_refusal(b), nullptr);
  EXPECT_EQ(p.controllers.healthy_standby(/*fresher_than=*/10), -1);
  EXPECT_TRUE(p.controllers.standby_fresher(9));
  // Silent for the deadline: no longer healthy.
  states_to(p, rig, 15);
  EXPECT_EQ(p.controllers.healthy_standby(), -1);
  // Non-finite: not healthy either.
  msg::Effort bad = rig.effort("b", 15, 1.0);
  bad.tau()[0] = std::nan("");
  p.controllers.keep_newest(b, bad);
  EXPECT_EQ(p.controllers.healthy_standby(), -1);
}

TEST(ControllerSet, ASwapIsScheduledAheadAndTakenOnceAtItsCycle) {
  CoreRig rig;
  rig.config.controllers = {"a", "b"};
  rig.config.samples = 1000;
  Parts p(rig);
  ASSERT_EQ(p.states.arrive(rig.state(3), rig.now(3), 2), PlantStates::Arrival::kNew);
  const int b = p.controllers.index("b");
  const auto past = p.controllers.schedule_swap(b, 3, "op");
  EXPECT_FALSE(past.ok);
  EXPECT_EQ(past.message, "cycle 3 has passed (the plant is at cycle 3)");
  EXPECT_FALSE(p.controllers.schedule_swap(b, 1000, "op").ok) << "past the run's end";
  EXPECT_TRUE(p.controllers.schedule_swap(b, 20, "op").ok);
  const auto again = p.controllers.schedule_swap(b, 30, "op2");
  EXPECT_EQ(again.message, "swap to 'b' at cycle 30 (replaces the swap to 'b' at cycle 20)");
  EXPECT_EQ(p.controllers.scheduled_at(), 30);
  EXPECT_EQ(p.controllers.take_due_swap(29), -1);
  EXPECT_EQ(p.controllers.take_due_swap(30), b);
  EXPECT_EQ(p.controllers.take_due_swap(31), -1) << "taken once";
  EXPECT_EQ(p.controllers.scheduled_by(), "op2");
  const auto& record = p.controllers.make_active(b, 30, msg::REASON_SWAP);
  EXPECT_EQ(p.controllers.active_id(), "b");
  EXPECT_EQ(record.seq(), 30u);
  EXPECT_STREQ(record.controller_id().c_str(), "b");
}

TEST(ControllerWatchdog, RealtimeFailsOverInItsWindowAndIsLostAtTheDeadline) {
  CoreRig rig(/*realtime=*/true);
  rig.config.controllers = {"a", "b"};
  rig.config.failover = {"b"};
  rig.config.failover_after_cycles = 3;
  Parts p(rig);
  states_to(p, rig, 10);
  p.watchdog.on_answer(10, rig.now(10));
  p.watchdog.on_forwarded(10);
  EXPECT_TRUE(p.watchdog.armed());
  using Kind = ControllerWatchdog::Finding::Kind;
  EXPECT_EQ(p.watchdog.judge(rig.link(12), p.controllers, 12, rig.now(12)).kind, Kind::kNone);
  // Silent for 3, no standby answers: nothing yet; one answers: it takes over.
  EXPECT_EQ(p.watchdog.judge(rig.link(13), p.controllers, 13, rig.now(13)).kind, Kind::kNone);
  states_to(p, rig, 13);
  p.controllers.keep_newest(p.controllers.index("b"), rig.effort("b", 13, 0.0));
  const auto& over = p.watchdog.judge(rig.link(13), p.controllers, 13, rig.now(13));
  EXPECT_EQ(over.kind, Kind::kFailOver);
  EXPECT_EQ(over.standby, p.controllers.index("b"));
  EXPECT_STREQ(over.why.data(), "no effort for 3 cycles, a standby answers");
  // At the deadline, without a standby: lost.
  rig.config.failover.clear();
  Parts alone(rig);
  alone.watchdog.on_answer(10, rig.now(10));
  alone.watchdog.on_forwarded(10);
  const auto& lost = alone.watchdog.judge(rig.link(15), alone.controllers, 15, rig.now(15));
  EXPECT_EQ(lost.kind, Kind::kLost);
  EXPECT_STREQ(lost.why.data(), "no effort for 5 cycles (deadline 5)");
}

TEST(ControllerWatchdog, AnsweringWithoutBeingForwardedIsLostToo) {
  CoreRig rig(/*realtime=*/true);
  Parts p(rig);
  p.watchdog.on_forwarded(10);
  for (long long k = 10; k <= 15; ++k) p.watchdog.on_answer(k, rig.now(k));
  const auto& f = p.watchdog.judge(rig.link(15), p.controllers, 15, rig.now(15));
  EXPECT_EQ(f.kind, ControllerWatchdog::Finding::Kind::kLost);
  EXPECT_STREQ(
      f.why.data(),
      "none of its efforts forwarded for 5 cycles (its newest answers a state 0 cycles old)");
}

TEST(ControllerWatchdog, LockstepNeedsADdsFlagConfirmedByAsLongASilence) {
  CoreRig rig;  // lockstep: no clock but the wall's
  Parts p(rig);
  p.watchdog.on_answer(10, rig.now(10));
  const std::int64_t later = rig.now(10) + static_cast<std::int64_t>(1e9);  // a second, silent
  using Kind = ControllerWatchdog::Finding::Kind;
  EXPECT_EQ(p.watchdog.judge(rig.link(11), p.controllers, 11, later).kind, Kind::kNone)
      << "silence alone is no loss in lockstep";
  p.watchdog.flag({later, 1, 0, /*liveliness_lost=*/1});
  EXPECT_EQ(p.watchdog.judge(rig.link(11), p.controllers, 11, later).kind, Kind::kLost);
  p.watchdog.on_answer(11, later);  // an answer clears the flag
  EXPECT_EQ(p.watchdog.judge(rig.link(11), p.controllers, 11, later + 10'000'000).kind,
            Kind::kNone);
}

TEST(SaturationWatch, SaturatedForTheSustainedTimeIsATripAndABreakStartsAgain) {
  CoreRig rig;
  rig.config.sustained_saturation_s = 5 * rig.config.dt;
  SupervisorCounts counts;
  PlantStates states(rig.config, rig.n, rig.robot.num_dof());
  EventRaiser events(rig.out, states);
  SaturationWatch watch(rig.config, events, counts);
  CheckResult saturated;
  saturated.add({Check::kEffortLimit, 1, 30.0, 20.0, false, Input::kEffort});
  const CheckResult clean;
  for (int k = 0; k < 4; ++k) EXPECT_EQ(watch.observe(saturated, k), nullptr);
  EXPECT_EQ(watch.observe(clean, 4), nullptr);  // a break
  for (int k = 5; k < 9; ++k) EXPECT_EQ(watch.observe(saturated, k), nullptr);
  const Verdict* v = watch.observe(saturated, 9);
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->check, Check::kSustainedSaturation);
  EXPECT_EQ(v->actuator, 1);
  EXPECT_EQ(counts.saturated, 9);
  EXPECT_EQ(rig.out.events.size(), 1u) << "one event per 100 ms: " << rig.out.events_text();
}

TEST(Resumption, AResetReTimesTheReferenceAndSaysWhoWhenItDrivesAgain) {
  CoreRig rig;
  rig.config.resume_lead_s = 10 * rig.config.dt;
  PlantStates states(rig.config, rig.n, rig.robot.num_dof());
  EventRaiser events(rig.out, states);
  Resumption resumption(rig.config, rig.out, events);
  resumption.accept("op", /*drives_faulted=*/true);
  EXPECT_TRUE(resumption.resetting());
  resumption.begin(100, 40, rig.state(100));
  EXPECT_FALSE(resumption.resetting());
  ASSERT_EQ(rig.out.resumes.size(), 1u);
  EXPECT_EQ(rig.out.resumes[0].segment(), 1u);
  EXPECT_EQ(rig.out.resumes[0].pause_seq(), 40u);
  EXPECT_EQ(rig.out.resumes[0].resume_seq(), 110u);
  EXPECT_EQ(rig.out.events.back().reason, msg::REASON_RESET);
  EXPECT_FALSE(resumption.due(109));
  EXPECT_TRUE(resumption.due(110));
  resumption.complete();
  EXPECT_FALSE(resumption.resuming());
  EXPECT_EQ(rig.out.events.back().reason, msg::REASON_RESUMED);
  EXPECT_TRUE(rig.out.has_event("reset by op: running (segment 1)"));
  resumption.accept("op", false);
  resumption.begin(200, -1, rig.state(200));
  resumption.cancel();
  EXPECT_FALSE(resumption.due(1000)) << "a stop calls the reset off";
  EXPECT_EQ(resumption.segment(), 2u) << "the announced segment stays announced";
}

TEST(WriterGate, AnotherIdentityOrWriterUnderAnIdIsRefusedAndTwoAtTheStartStopTheCell) {
  CoreRig rig;
  rig.config.controllers = {"a", "b"};
  rig.config.controller_keys = {0x1111, 0};
  Parts p(rig);
  using A = WriterGate::Admission;
  const msg::Effort a = rig.effort("a", 0, 0.0);
  const msg::Effort b = rig.effort("b", 0, 0.0);
  EXPECT_EQ(p.gate.admit(a, 0, /*writer=*/5, /*key=*/0x2222), A::kRefused);
  EXPECT_EQ(rig.out.rejections_of("foreign_identity"), 1);
  EXPECT_EQ(p.gate.admit(a, 0, 5, 0x1111), A::kAdmitted);
  EXPECT_EQ(p.gate.admit(b, 1, 6, 0), A::kAdmitted);
  EXPECT_EQ(p.gate.admit(b, 1, 7, 0), A::kConflictAtStart) << "two writers under 'b' at the gate";
  EXPECT_EQ(p.gate.admit(b, 1, 7, 0), A::kRefused) << "once";
  EXPECT_EQ(p.gate.conflict().controller, 1);
  EXPECT_EQ(rig.out.rejections_of("writer_conflict"), 2);
  EXPECT_EQ(p.gate.admit(b, -1, 7, 0), A::kAdmitted) << "not the graph's: the core's to judge";
}

TEST(WriterGate, AfterTheStartAnotherWriterIsForeign) {
  CoreRig rig;
  Parts p(rig);
  const msg::Effort a = rig.effort("a", 1, 0.0);
  EXPECT_EQ(p.gate.admit(a, 0, 5, 0), WriterGate::Admission::kAdmitted);
  p.gate.start();
  EXPECT_EQ(p.gate.admit(a, 0, 9, 0), WriterGate::Admission::kRefused);
  EXPECT_EQ(rig.out.rejections_of("foreign_writer"), 1);
  EXPECT_EQ(p.counts.foreign, 1);
  p.gate.on_writer_gone(5);
  EXPECT_EQ(p.gate.admit(a, 0, 9, 0), WriterGate::Admission::kAdmitted) << "its new process";
}

TEST(EffortArbiter, AnAnswerIsPendingForItsStateEarlyForALaterOneAndStaleWhenAnswered) {
  CoreRig rig;
  Parts p(rig);
  p.stops.set_mode(Mode::kRunning, "");
  ASSERT_EQ(p.states.arrive(rig.state(0), rig.now(0), -1), PlantStates::Arrival::kNew);
  EXPECT_EQ(p.arbiter.file(rig.effort("a", 0, 1.0), 0, 0, false, true, false), nullptr);
  ASSERT_TRUE(p.arbiter.has_pending());
  EXPECT_EQ(p.arbiter.pending().seq(), 0u);
  EXPECT_EQ(p.arbiter.file(rig.effort("a", 1, 1.0), 1, 0, false, true, false), nullptr);
  p.commands.send(msg::MODE_RUN, JointVector::Zero(rig.n), &p.arbiter.pending());
  (void)p.arbiter.take_pending();
  ASSERT_EQ(p.states.arrive(rig.state(1), rig.now(1), 0), PlantStates::Arrival::kNew);
  p.arbiter.on_new_state();
  ASSERT_TRUE(p.arbiter.has_pending()) << "the early answer, for its state";
  EXPECT_EQ(p.arbiter.pending().seq(), 1u);
  // A second, different answer to the state just answered: a stale verdict for the core.
  const Verdict* v = p.arbiter.file(rig.effort("a", 0, 2.0), 0, 1, false, true, false);
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->check, Check::kStaleSeq);
  msg::Effort warming = rig.effort("a", 1, 0.0);
  warming.ready(false);
  EXPECT_EQ(p.arbiter.file(warming, 1, 1, false, true, false), nullptr);
  EXPECT_EQ(rig.out.rejections_of("not_ready"), 1);
  EXPECT_EQ(p.counts.not_ready, 1);
}

TEST(StopMachine, ATripLatchesItsCheckAndAHoldTripIsTorqueOff) {
  CoreRig rig;
  Parts p(rig);
  ASSERT_EQ(p.states.arrive(rig.state(0), rig.now(0), -1), PlantStates::Arrival::kNew);
  p.stops.set_mode(Mode::kRunning, "");
  p.stops.trip({Check::kJointVelocity, 0, 9.0, 5.0, true, Input::kJointVelocity}, msg::STOP_CAT2);
  EXPECT_EQ(p.stops.mode(), Mode::kStopping);
  EXPECT_TRUE(p.stops.fault());
  EXPECT_EQ(p.stops.fault_cause(), "joint_velocity");
  EXPECT_EQ(p.stops.paused_at(), 0);
  EXPECT_EQ(p.stops.refusal_under_way(), "a stop is under way");
  p.stops.set_mode(Mode::kHolding, "holding");
  p.stops.trip({Check::kWorkspace, 0, 1.0, 0.5, true, Input::kPose}, msg::STOP_CAT1);
  EXPECT_EQ(p.stops.mode(), Mode::kStopped) << "any trip in a hold is torque off";
  EXPECT_EQ(p.stops.node_state(), msg::NODE_FAULT);
  p.stops.command();
  EXPECT_EQ(rig.last().mode(), msg::MODE_TORQUE_OFF);
  p.stops.clear_for_resume();
  EXPECT_FALSE(p.stops.fault());
}

TEST(DriveCommands, ACommandCarriesItsLawWithinABoxInsideTheEffortLimits) {
  CoreRig rig;
  Parts p(rig);
  ASSERT_EQ(p.states.arrive(rig.state(0), rig.now(0), -1), PlantStates::Arrival::kNew);
  JointVector q = rig.q_home, q_dot = JointVector::Zero(rig.n);
  PoseVector X = rig.home;
  ASSERT_FALSE(p.checker.check_state(0, q, q_dot, X).tripped);
  msg::Effort law = rig.effort("a", 0, 1.0);
  for (int i = 0; i < rig.n; ++i) law.kp()[i] = 100, law.kd()[i] = 5;
  JointVector tau = JointVector::Constant(rig.n, 1.0);
  EXPECT_FALSE(p.commands.send(msg::MODE_RUN, tau, &law)) << "for the newest state: not late";
  const msg::Command& c = rig.last();
  EXPECT_EQ(p.commands.answered(), 0);
  for (int i = 0; i < rig.n; ++i) {
    EXPECT_EQ(c.kp()[i], 100);
    EXPECT_LE(c.tau_min()[i], 1.0);
    EXPECT_GE(c.tau_max()[i], 1.0);
    EXPECT_LE(c.tau_max()[i], rig.config.limits.effort_max[i]);
    EXPECT_GE(c.tau_min()[i], -rig.config.limits.effort_max[i]);
  }
  EXPECT_EQ(p.commands.applied(), tau);
  p.commands.send(msg::MODE_TORQUE_OFF, tau);
  EXPECT_TRUE(p.commands.applied().isZero());
  EXPECT_EQ(rig.last().tau_max()[0], 0.0);
}

}  // namespace
}  // namespace pkm::supervisor
