// SupervisorCore without DDS: each test feeds states, efforts and requests as the plant, the
// controllers and an operator would, and checks the commands, records and events that leave.
#include "pkm/supervisor/supervisor_core.h"

#include <cmath>

#include <gtest/gtest.h>

#include "supervisor_core_harness.h"

namespace pkm::supervisor {
namespace {

using testing::CoreRig;

double tau0(const msg::Command& c) {
  return c.tau()[0];
}

// Lockstep cycles from `from` up to the newest resume's cycle (excluded), each answered by the
// stop (the hold, or torque off): the resume cycle.
long long cycle_to_resume(CoreRig& rig, long long from, double tau) {
  EXPECT_FALSE(rig.out.resumes.empty());
  const auto R = static_cast<long long>(rig.out.resumes.back().resume_seq());
  for (long long k = from; k < R; ++k) {
    rig.cycle(k, tau);
    EXPECT_NE(rig.core->mode(), Mode::kRunning) << "cycle " << k << ", before the resume " << R;
  }
  return R;
}

// A category-2 stop from rest, run until the hold: the next cycle's seq.
long long hold(CoreRig& rig) {
  rig.cycle(0, 0.0);
  EXPECT_TRUE(rig.core->request(msg::VERB_STOP, "2", "test", rig.link(0)).ok);
  long long k = 1;
  for (; k < 2000 && rig.core->mode() != Mode::kHolding; ++k) rig.cycle(k, 0.0);
  return k;
}

TEST(SupervisorCore, ForwardsTheActiveControllersEffortOnePerState) {
  CoreRig rig;
  rig.config.controllers = {"a", "b"};
  auto& core = rig.make();
  for (int k = 0; k < 5; ++k) {
    core.on_effort(rig.effort("b", k, 9.0), rig.now(k));  // a shadow: never forwarded
    rig.cycle(k, 0.5);
  }
  ASSERT_EQ(rig.out.commands.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(rig.out.commands[k].seq(), static_cast<std::uint64_t>(k));
    EXPECT_EQ(rig.out.commands[k].mode(), msg::MODE_RUN);
    EXPECT_DOUBLE_EQ(tau0(rig.out.commands[k]), 0.5);
  }
  EXPECT_EQ(core.mode(), Mode::kRunning);
  EXPECT_EQ(core.counts().shadows, 5);
}

TEST(SupervisorCore, AStateIsAnsweredOnceAndAResentStateGetsTheSameCommand) {
  CoreRig rig;
  auto& core = rig.make();
  rig.cycle(0, 0.5);
  core.on_state(rig.state(0), rig.now(0));              // lockstep: the plant re-sent it
  core.on_effort(rig.effort("a", 0, 0.5), rig.now(0));  // … and the controller answered again
  core.step(rig.link(0));
  ASSERT_EQ(rig.out.commands.size(), 2u);
  EXPECT_EQ(rig.out.commands[1].seq(), 0u);
  EXPECT_EQ(rig.out.rejections_of("repeated_seq"), 1);
  EXPECT_EQ(core.counts().rejected, 0);
}

// Defect 3: an effort of another robot, or of another size, is a trip (default category 0).
TEST(SupervisorCore, AnEffortOfAnotherRobotOrSizeIsATorqueOffTrip) {
  for (int variant = 0; variant < 2; ++variant) {
    CoreRig rig;
    auto& core = rig.make();
    rig.cycle(0, 0.5);
    auto e = rig.effort("a", 1, 0.5);
    if (variant == 0)
      e.robot_id(testing::kRobotId + 1);
    else
      e.actuator_count(static_cast<std::uint16_t>(rig.n + 1));
    core.on_state(rig.state(1), rig.now(1));
    core.on_effort(e, rig.now(1));
    core.step(rig.link(1));
    EXPECT_EQ(core.mode(), Mode::kStopped) << variant;
    EXPECT_EQ(rig.last().mode(), msg::MODE_TORQUE_OFF);
    EXPECT_EQ(rig.out.rejections_of("wrong_robot"), 1);
    EXPECT_EQ(core.stops().fault_cause(), "wrong_robot");
  }
}

// Defect 5, efforts: a huge seq is rejected, recorded, and never feeds the watchdog.
TEST(SupervisorCore, AnEffortFromTheFutureNeverMovesTheWatchdog) {
  CoreRig rig(/*realtime=*/true);
  auto& core = rig.make();
  for (int k = 0; k < 10; ++k) rig.cycle(k, 0.5);
  core.on_effort(rig.effort("a", 1'000'000'000'000LL, 0.5), rig.now(10));
  long long k = 10;
  for (; k < 30 && core.mode() == Mode::kRunning; ++k) {  // the controller falls silent
    core.on_state(rig.state(k), rig.now(k));
    core.step(rig.link(k));
  }
  EXPECT_EQ(rig.out.rejections_of("future_seq"), 1);
  EXPECT_NE(core.mode(), Mode::kRunning);
  EXPECT_EQ(core.stops().fault_cause(), kControllerLost);
  EXPECT_EQ(k, 10 + rig.config.deadline_cycles) << "the watchdog fires on time";
}

// Defect 5, states: a state claiming a seq the plant cannot have reached is ignored; the
// genuine states after it are answered. Failed before: every later state looked old.
TEST(SupervisorCore, AStateFromTheFutureIsIgnoredAndLaterStatesAreAnswered) {
  for (const bool realtime : {false, true}) {
    CoreRig rig(realtime);
    auto& core = rig.make();
    for (int k = 0; k < 10; ++k) rig.cycle(k, 0.5);
    core.on_state(rig.state(5'000), rig.now(10));
    for (int k = 10; k < 20; ++k) rig.cycle(k, 0.5);
    EXPECT_EQ(rig.last().seq(), 19u) << "realtime " << realtime;
    EXPECT_EQ(rig.out.commands.size(), 20u);
    EXPECT_EQ(core.counts().future_states, 1);
    const auto* e = rig.out.first(msg::REASON_OUT_OF_ORDER_SEQ, msg::STOP_NONE);
    ASSERT_NE(e, nullptr) << rig.out.events_text();
    EXPECT_EQ(e->value, 5000);
    EXPECT_EQ(core.mode(), Mode::kRunning);
  }
}

// Defect 12: after a swap, the old controller's early answer (for a state not yet received) is
// not the new controller's: it must not be forwarded. Failed before: it was, once, and the new
// controller's answer to that state was then rejected as stale.
TEST(SupervisorCore, AfterASwapTheOldControllersEarlyEffortIsNotForwarded) {
  CoreRig rig(false, /*handover_s=*/0.0);
  rig.config.controllers = {"a", "b"};
  auto& core = rig.make();
  for (int k = 0; k < 5; ++k) {
    core.on_effort(rig.effort("b", k, 2.0), rig.now(k));
    rig.cycle(k, 1.0);
  }
  core.on_effort(rig.effort("a", 5, 1.0), rig.now(5));  // "a" answers before state 5 arrives
  const auto reply = core.request(msg::VERB_SWAP, "b", "test", rig.link(4));
  ASSERT_TRUE(reply.ok) << reply.message;
  core.on_state(rig.state(5), rig.now(5));
  core.step(rig.link(5));  // b has not answered state 5 yet
  EXPECT_EQ(rig.out.commands.size(), 5u) << "state 5 waits for the active controller's answer";
  core.on_effort(rig.effort("b", 5, 2.0), rig.now(5));
  core.step(rig.link(5));
  ASSERT_EQ(rig.last().seq(), 5u);
  EXPECT_DOUBLE_EQ(tau0(rig.last()), 2.0) << "command 5 must be b's";
  EXPECT_EQ(rig.out.rejections_of("stale_seq"), 0);
}

// Defect 12: a controller asking for more than the limit runs saturated for at most
// sustained_saturation_s, then the stop its reaction says.
TEST(SupervisorCore, SustainedSaturationIsATripAfterItsDuration) {
  CoreRig rig;
  rig.config.sustained_saturation_s = 0.05;
  auto& core = rig.make();
  const double limit = rig.robot.effort_limits()[0];
  const long long cycles = std::lround(0.05 / rig.config.dt);
  rig.cycle(0, 0.5);
  // Saturated for a while, then not: the streak starts again.
  for (long long k = 1; k < cycles; ++k) rig.cycle(k, 2 * limit);
  rig.cycle(cycles, 0.5);
  EXPECT_EQ(core.mode(), Mode::kRunning);
  long long k = cycles + 1;
  for (; k < 3 * cycles && core.mode() == Mode::kRunning; ++k) {
    rig.cycle(k, 2 * limit);
    EXPECT_LE(std::abs(tau0(rig.last())), limit);
  }
  EXPECT_EQ(k - (cycles + 1), cycles) << "trips after exactly its duration";
  EXPECT_EQ(core.mode(), Mode::kStopping);
  EXPECT_EQ(core.stops().fault_cause(), "sustained_saturation");
}

// Defect 2: the stop's efforts pass the same checks: with an effort limit below what holding
// the Delta takes, the category-1 stop cannot be made within it and escalates to torque off.
TEST(SupervisorCore, AStopThatBreaksTheEffortLimitIsTorqueOff) {
  CoreRig rig;
  rig.config.limits.effort_max = JointVector::Constant(rig.n, 1e-3);
  rig.config.limits.effort_action = Action::kTrip;
  auto& core = rig.make();
  rig.cycle(0, 0.0);
  const auto reply = core.request(msg::VERB_STOP, "1", "test", rig.link(0));
  ASSERT_TRUE(reply.ok);
  for (int k = 1; k < 5; ++k) rig.cycle(k, 0.0);
  EXPECT_EQ(core.mode(), Mode::kStopped);
  EXPECT_NE(rig.out.first(msg::REASON_EFFORT_LIMIT, msg::STOP_CAT0), nullptr)
      << "the stopping effort fails the effort limit: " << rig.out.events_text();
  for (const auto& c : rig.out.commands)
    for (int i = 0; i < rig.n; ++i) EXPECT_LE(std::abs(c.tau()[i]), 1e-3);
}

// Defect 12: a stop argument that is not 0, 1 or 2 stops nothing (it parsed as category 0).
TEST(SupervisorCore, AStopArgumentOtherThan012IsRefused) {
  CoreRig rig;
  auto& core = rig.make();
  rig.cycle(0, 0.5);
  for (const char* arg : {"x", "3", "01", "-1"}) {
    const auto reply = core.request(msg::VERB_STOP, arg, "test", rig.link(0));
    EXPECT_FALSE(reply.ok) << arg;
  }
  EXPECT_EQ(core.mode(), Mode::kRunning);
}

// Defect 1: the drives' own fault latches the supervisor; a reset first resets the drives
// (torque-off commands carry FAULT_RESET) and runs only once a state says the fault is gone.
TEST(SupervisorCore, ADriveFaultLatchesUntilTheDrivesAreReset) {
  CoreRig rig;
  auto& core = rig.make();
  for (int k = 0; k < 3; ++k) rig.cycle(k, 0.5);
  auto faulted = [&](long long k) {
    core.on_state(rig.state(k, msg::STATE_FLAG_BRAKES_ON | msg::STATE_FLAG_DRIVE_FAULT),
                  rig.now(k));
    core.on_effort(rig.effort("a", k, 0.5), rig.now(k));
    core.step(rig.link(k));
  };
  faulted(3);
  EXPECT_EQ(core.mode(), Mode::kStopped);
  EXPECT_EQ(core.stops().fault_cause(), kDriveFault);
  faulted(4);
  EXPECT_EQ(rig.last().mode(), msg::MODE_TORQUE_OFF);
  EXPECT_EQ(rig.last().control(), 0) << "no fault reset without a request";
  const auto reply = core.request(msg::VERB_RESET, "", "test", rig.link(4));
  ASSERT_TRUE(reply.ok) << reply.message;
  faulted(5);
  EXPECT_EQ(rig.last().mode(), msg::MODE_TORQUE_OFF);
  EXPECT_EQ(rig.last().control(), msg::COMMAND_CONTROL_FAULT_RESET);
  EXPECT_EQ(core.mode(), Mode::kStopped);
  rig.cycle(6, 0.5);  // the drives left their fault: the reset goes ahead, re-timed
  EXPECT_EQ(core.mode(), Mode::kStopped);
  EXPECT_EQ(rig.last().control(), 0) << "the drives' fault is reset";
  const long long R = cycle_to_resume(rig, 7, 0.5);
  rig.cycle(R, 0.5);
  EXPECT_EQ(core.mode(), Mode::kRunning);
  EXPECT_EQ(rig.last().mode(), msg::MODE_RUN);
}

// Defect 6 (part): from torque off, re-entry only from standstill.
TEST(SupervisorCore, AResetFromTorqueOffIsRefusedWhileThePlatformMoves) {
  CoreRig rig;
  auto& core = rig.make();
  rig.cycle(0, 0.5);
  ASSERT_TRUE(core.request(msg::VERB_STOP, "0", "test", rig.link(0)).ok);
  auto moving = rig.state(1);
  for (int i = 0; i < rig.n; ++i) moving.qdot()[i] = 1.0;  // rad/s on every arm
  core.on_state(moving, rig.now(1));
  core.step(rig.link(1));
  const auto refused = core.request(msg::VERB_RESET, "", "test", rig.link(1));
  EXPECT_FALSE(refused.ok);
  EXPECT_NE(refused.message.find("not at standstill"), std::string::npos) << refused.message;
  rig.cycle(2, 0.5);  // at rest
  const auto accepted = core.request(msg::VERB_RESET, "", "test", rig.link(2));
  EXPECT_TRUE(accepted.ok) << accepted.message;
  EXPECT_TRUE(core.resumption().resuming());
  rig.cycle(cycle_to_resume(rig, 3, 0.5), 0.5);
  EXPECT_EQ(core.mode(), Mode::kRunning);
}

// Defect 6 (part): from a hold, the rate limit stays in force across the reset.
TEST(SupervisorCore, AResumeFromAHoldIsRateLimitedFromTheHoldingEffort) {
  CoreRig rig;
  rig.config.limits.effort_rate_max = JointVector::Constant(rig.n, 100.0);  // N·m/s
  auto& core = rig.make();
  const long long k = hold(rig);
  ASSERT_EQ(core.mode(), Mode::kHolding);
  const double holding = tau0(rig.last());
  ASSERT_TRUE(core.request(msg::VERB_RESET, "", "test", rig.link(k)).ok);
  const long long R = cycle_to_resume(rig, k, holding);
  ASSERT_EQ(core.mode(), Mode::kHolding);
  const double held = tau0(rig.last());
  rig.cycle(R, held + 50.0);
  ASSERT_EQ(core.mode(), Mode::kRunning);
  EXPECT_LE(std::abs(tau0(rig.last()) - held), 100.0 * rig.config.dt * (1 + 1e-9));
}

// Defect 6: a reset re-times the reference. The resume names the stop's cycle, the pose to
// re-enter from and the first re-timed cycle; until then the stop commands; from then on only an
// effort computed on the new reference drives, and one on the old reference is on record, never
// applied (a controller that learnt of the resume late answers again).
TEST(SupervisorCore, AResetReTimesTheReferenceFromItsResumeCycle) {
  CoreRig rig;
  rig.config.resume_lead_s = 0.05;
  rig.config.reentry_s = 0.5;
  auto& core = rig.make();
  for (int k = 0; k < 10; ++k) rig.cycle(k, 0.5);
  ASSERT_TRUE(core.request(msg::VERB_STOP, "0", "test", rig.link(10)).ok);
  for (int k = 10; k < 30; ++k) rig.cycle(k, 0.5);
  ASSERT_TRUE(core.request(msg::VERB_RESET, "", "test", rig.link(29)).ok);
  ASSERT_EQ(rig.out.resumes.size(), 1u);
  auto events_of = [&](msg::EventReason reason) {
    std::vector<std::uint64_t> seqs;
    for (const auto& e : rig.out.events)
      if (e.reason == reason && e.stop == msg::STOP_NONE) seqs.push_back(e.seq);
    return seqs;
  };
  EXPECT_EQ(events_of(msg::REASON_RESET).size(), 1u);  // typed: pkmctl reads no prose
  EXPECT_TRUE(events_of(msg::REASON_RESUMED).empty());
  const msg::Resume& r = rig.out.resumes.back();
  EXPECT_EQ(r.robot_id(), testing::kRobotId);
  EXPECT_EQ(r.segment(), 1u);
  EXPECT_EQ(core.resumption().segment(), 1u);
  EXPECT_EQ(r.pause_seq(), 9u) << "the last cycle the controller drove was 9; stopped at 10";
  EXPECT_EQ(r.resume_seq(), 29u + 50u);
  EXPECT_EQ(r.reentry_cycles(), 500u);
  EXPECT_EQ(r.pose_count(), rig.home.size());
  for (int i = 0; i < rig.home.size(); ++i) EXPECT_EQ(r.x_from()[i], rig.home[i]);
  const auto refused = core.request(msg::VERB_RESET, "", "test", rig.link(30));
  EXPECT_FALSE(refused.ok);
  EXPECT_NE(refused.message.find("a reset is under way: resuming at cycle 79"), std::string::npos)
      << refused.message;
  const long long R = cycle_to_resume(rig, 30, 0.5);
  EXPECT_EQ(rig.last().mode(), msg::MODE_TORQUE_OFF);
  // The resume cycle: an answer on the old reference first.
  const auto commands = rig.out.commands.size();
  auto old = rig.effort("a", R, 0.5);
  old.segment(0);
  core.on_state(rig.state(R), rig.now(R));
  core.on_effort(old, rig.now(R));
  core.step(rig.link(R));
  EXPECT_EQ(core.mode(), Mode::kRunning);
  EXPECT_EQ(rig.out.commands.size(), commands) << "lockstep waits for an answer on the reference";
  EXPECT_EQ(rig.out.rejections_of("old_reference"), 1);
  core.on_effort(rig.effort("a", R, 0.5), rig.now(R));  // answered again, on segment 1
  core.step(rig.link(R));
  ASSERT_EQ(rig.out.commands.size(), commands + 1);
  EXPECT_EQ(rig.last().seq(), static_cast<std::uint64_t>(R));
  EXPECT_EQ(rig.last().mode(), msg::MODE_RUN);
  EXPECT_EQ(events_of(msg::REASON_RESUMED),
            std::vector<std::uint64_t>{static_cast<std::uint64_t>(R)});
}

// A stop while a reset waits for its resume cycle calls the reset off: nothing runs at the
// resume cycle, and the next reset re-times again (a newer segment).
TEST(SupervisorCore, AStopWhileResumingCallsTheResumeOff) {
  CoreRig rig;
  auto& core = rig.make();
  rig.cycle(0, 0.5);
  ASSERT_TRUE(core.request(msg::VERB_STOP, "0", "test", rig.link(0)).ok);
  rig.cycle(1, 0.5);
  ASSERT_TRUE(core.request(msg::VERB_RESET, "", "test", rig.link(1)).ok);
  const auto R = static_cast<long long>(rig.out.resumes.back().resume_seq());
  rig.cycle(2, 0.5);
  ASSERT_TRUE(core.request(msg::VERB_STOP, "0", "test", rig.link(2)).ok);
  EXPECT_FALSE(core.resumption().resuming());
  for (long long k = 3; k <= R + 5; ++k) {
    rig.cycle(k, 0.5);
    ASSERT_EQ(rig.last().mode(), msg::MODE_TORQUE_OFF) << k;
  }
  ASSERT_TRUE(core.request(msg::VERB_RESET, "", "test", rig.link(R + 5)).ok);
  EXPECT_EQ(rig.out.resumes.back().segment(), 2u);
  rig.cycle(cycle_to_resume(rig, R + 6, 0.5), 0.5);
  EXPECT_EQ(rig.last().mode(), msg::MODE_RUN);
}

// Defect 7: after a rejected effort the rate limit's baseline is what the plant still applies.
TEST(SupervisorCore, AfterARejectionTheRateBaselineIsTheAppliedEffort) {
  CoreRig rig;
  rig.config.limits.effort_rate_max = JointVector::Constant(rig.n, 100.0);
  rig.config.limits.effort_rate_action = Action::kTrip;
  rig.config.reactions.by_check[static_cast<int>(Check::kEffortRate)] = msg::STOP_NONE;
  auto& core = rig.make();
  rig.cycle(0, 1.0);
  for (int k = 1; k < 20; ++k) rig.cycle(k, 1.0);
  rig.cycle(20, 50.0);  // a jump: rejected, the plant keeps 1.0
  EXPECT_EQ(rig.out.rejections_of("effort_rate"), 1);
  rig.cycle(21, 1.05);  // small against 1.0, not against 0
  EXPECT_EQ(rig.out.rejections_of("effort_rate"), 1);
  EXPECT_DOUBLE_EQ(tau0(rig.last()), 1.05);
  EXPECT_EQ(core.mode(), Mode::kRunning);
}

// Defect 8: a hold that drifts beyond its bound is torque off.
TEST(SupervisorCore, AHoldThatDriftsIsTorqueOff) {
  CoreRig rig;
  auto& core = rig.make();
  const long long k = hold(rig);
  ASSERT_EQ(core.mode(), Mode::kHolding);
  // The platform sinks 5 mm (a payload the hold cannot carry).
  PoseVector X = rig.home;
  X[2] -= 0.005;
  const JointVector q = rig.robot.inverse_geometry(X);
  auto s = rig.state(k);
  for (int i = 0; i < rig.n; ++i) s.q()[i] = q[i];
  for (int i = 0; i < X.size(); ++i) s.x()[i] = X[i];
  core.on_state(s, rig.now(k));
  core.step(rig.link(k));
  EXPECT_EQ(core.mode(), Mode::kStopped);
  EXPECT_EQ(rig.last().mode(), msg::MODE_TORQUE_OFF);
  const auto* drift = rig.out.first(msg::REASON_WORKSPACE_LIMIT, msg::STOP_CAT0);
  ASSERT_NE(drift, nullptr) << rig.out.events_text();
  EXPECT_EQ(drift->limit, rig.config.hold_drift_max_m);
  EXPECT_GT(drift->value, drift->limit);
}

// The watchdog in realtime: silent for deadline_cycles states → the configured stop; in
// lockstep only a DDS deadline or liveliness loss confirmed by as long a silence.
TEST(SupervisorCore, TheWatchdogCountsThePlantsCycles) {
  CoreRig rig(/*realtime=*/true);
  auto& core = rig.make();
  for (int k = 0; k < 10; ++k) rig.cycle(k, 0.5);
  long long k = 10;
  for (; k < 40 && core.mode() == Mode::kRunning; ++k) {
    core.on_state(rig.state(k), rig.now(k));
    core.step(rig.link(k));
  }
  EXPECT_EQ(k, 10 + rig.config.deadline_cycles);
  EXPECT_NE(rig.out.first(msg::REASON_LIVELINESS_LOST, msg::STOP_CAT1), nullptr)
      << rig.out.events_text();

  CoreRig lockstep(false);
  auto& core2 = lockstep.make();
  for (int j = 0; j < 10; ++j) lockstep.cycle(j, 0.5);
  for (int j = 10; j < 40; ++j) {  // no effort, no DDS flag: the plant waits, nothing is lost
    core2.on_state(lockstep.state(10), lockstep.now(j));
    core2.step(lockstep.link(j));
  }
  EXPECT_EQ(core2.mode(), Mode::kRunning);
  auto flagged = lockstep.link(40);
  flagged.liveliness_lost = 1;
  core2.step(flagged);
  EXPECT_NE(core2.mode(), Mode::kRunning);
}

// Realtime, a late effort (a busy host) is still forwarded within late_effort_cycles, as the
// command for its own state — its seq and the measurement its law saw, which the drives run it
// against at its age — in increasing seq; older than that, or older than a command sent, it is
// stale: rejected, recorded, never applied.
TEST(SupervisorCore, ALateEffortIsTheCommandForItsOwnState) {
  CoreRig rig(/*realtime=*/true);
  rig.config.late_effort_cycles = 3;
  rig.config.deadline_cycles = 10;
  auto& core = rig.make();
  for (int k = 0; k < 10; ++k) rig.cycle(k, 0.5);
  auto moved = [&](long long k) {  // every state its own measurement
    msg::JointState s = rig.state(k);
    for (int i = 0; i < rig.n; ++i) s.q()[i] += 1e-4 * static_cast<double>(k - 9 + i);
    return s;
  };
  for (long long k = 10; k <= 12; ++k) {  // three states, no answer yet
    core.on_state(moved(k), rig.now(k));
    core.step(rig.link(k));
  }
  ASSERT_EQ(rig.last().seq(), 9u) << "nothing forwarded without an effort";
  core.on_effort(rig.effort("a", 10, 0.5), rig.now(12));
  core.step(rig.link(12));
  ASSERT_EQ(rig.last().seq(), 10u);
  EXPECT_EQ(rig.last().mode(), msg::MODE_RUN);
  EXPECT_EQ(rig.last().state_stamp_ns(), rig.now(10));
  for (int i = 0; i < rig.n; ++i) EXPECT_EQ(rig.last().q_at()[i], moved(10).q()[i]) << i;
  // Two late answers in one batch: the newer one only (commands leave in increasing seq).
  core.on_state(moved(13), rig.now(13));
  core.on_effort(rig.effort("a", 12, 0.5), rig.now(13));
  core.on_effort(rig.effort("a", 11, 0.5), rig.now(13));
  core.step(rig.link(13));
  EXPECT_EQ(rig.last().seq(), 12u);
  for (int i = 0; i < rig.n; ++i) EXPECT_EQ(rig.last().q_at()[i], moved(12).q()[i]) << i;
  const auto sent = rig.out.commands.size();
  // Four cycles late, with late_effort_cycles 3: stale.
  for (long long k = 14; k <= 17; ++k) core.on_state(moved(k), rig.now(k));
  core.on_effort(rig.effort("a", 13, 0.5), rig.now(17));
  core.step(rig.link(17));
  EXPECT_EQ(rig.out.commands.size(), sent);
  EXPECT_EQ(rig.out.rejections_of("stale_seq"), 1);
  EXPECT_EQ(core.counts().late_forwarded, 2);
  EXPECT_EQ(core.mode(), Mode::kRunning);

  // Lockstep never sees one (the plant waits for each answer): the bound does not apply.
  CoreRig lockstep(false);
  lockstep.config.late_effort_cycles = 3;
  auto& core2 = lockstep.make();
  for (int k = 0; k < 10; ++k) lockstep.cycle(k, 0.5);
  core2.on_state(lockstep.state(10), lockstep.now(10));
  core2.on_state(lockstep.state(11), lockstep.now(11));
  core2.on_effort(lockstep.effort("a", 10, 0.5), lockstep.now(11));
  core2.step(lockstep.link(11));
  EXPECT_EQ(lockstep.last().seq(), 9u);
}

// A late effort is judged at the pose of the state it answers — the one its command names (seq,
// q_at) and the drives' box is about — not at the newest state's: the internal force (I − R)Γ
// moves with R at the pose [4.47]. Dual-V, realtime: states 10 and 11 at two poses, then an
// effort for state 10 free of internal force at state 11's pose only. Measured before: judged at
// state 11's pose, it left as state 10's command with ‖(I − R)Γ‖ = 10.05 there (bound 0.5), and
// every corner of its drive box about as far over.
TEST(SupervisorCore, ALateEffortIsBoundedAtThePoseOfItsOwnState) {
  CoreRig rig(/*realtime=*/true, 0.0, "dual_v");
  rig.config.late_effort_cycles = 3;
  rig.config.deadline_cycles = 10;
  const double bound = 0.5;
  rig.config.limits.internal_force_norm_max = bound;
  rig.config.limits.internal_force_action = Action::kSaturate;
  auto& core = rig.make();
  const auto& d = rig.robot.description();
  const PoseVector own = rig.robot.pose_from_offset(0.4 * d.workspace_max);
  const PoseVector newest = rig.robot.pose_from_offset(0.4 * d.workspace_min);
  auto at = [&](long long k, const PoseVector& X) {
    msg::JointState s = rig.state(k);
    const JointVector q = rig.robot.inverse_geometry(X);
    for (int i = 0; i < rig.n; ++i) s.q()[i] = q[i];
    for (int i = 0; i < X.size(); ++i) s.x()[i] = X[i];
    return s;
  };
  auto internal_projector = [&](const PoseVector& X) {  // A = I − R at X [4.47]
    JointMatrix R;
    rig.robot.internal_force_projector(
        rig.robot.kinematics_from_pose(X, PoseVector::Zero(X.size())), R);
    return JointMatrix(JointMatrix::Identity(rig.n, rig.n) - R);
  };
  const JointMatrix a_own = internal_projector(own), a_newest = internal_projector(newest);
  for (int k = 0; k < 10; ++k) rig.cycle(k, 0.0);
  core.on_state(at(10, own), rig.now(10));
  core.step(rig.link(10));
  core.on_state(at(11, newest), rig.now(11));
  core.step(rig.link(11));
  // Within the effort limits, no internal force at the newest pose, much at its own state's.
  const JointVector tau =
      (JointMatrix::Identity(rig.n, rig.n) - a_newest) * (0.3 * rig.robot.effort_limits());
  ASSERT_LT((a_newest * tau).norm(), 1e-9);
  ASSERT_GT((a_own * tau).norm(), 10 * bound);
  msg::Effort late = rig.effort("a", 10, 0.0);
  for (int i = 0; i < rig.n; ++i) late.tau()[i] = tau[i];
  core.on_effort(late, rig.now(11));
  core.step(rig.link(11));
  const msg::Command& c = rig.last();
  ASSERT_EQ(c.seq(), 10u);
  ASSERT_EQ(c.mode(), msg::MODE_RUN);
  JointVector sent(rig.n);
  for (int i = 0; i < rig.n; ++i) sent[i] = c.tau()[i];
  EXPECT_LE((a_own * sent).norm(), bound * (1 + 1e-9)) << "at the pose of the state it answers";
  for (int corner = 0; corner < (1 << rig.n); ++corner) {  // the box the drives may reach
    for (int i = 0; i < rig.n; ++i) sent[i] = (corner >> i) & 1 ? c.tau_max()[i] : c.tau_min()[i];
    EXPECT_LE((a_own * sent).norm(), bound * (1 + 1e-9)) << "drive box corner " << corner;
  }
  EXPECT_EQ(core.counts().late_forwarded, 1);
  EXPECT_EQ(core.mode(), Mode::kRunning);
}

// A controller that keeps answering, but later than late_effort_cycles (CPU-starved), has none
// of its efforts forwarded: it is as lost as a silent one, and the configured stop comes before
// the drives' own watchdog. Measured before: efforts 23–51 cycles late, all rejected as stale,
// no stop, and the drives removed torque after 150 cycles without a command.
TEST(SupervisorCore, AControllerThatOnlyAnswersTooLateIsLost) {
  for (const int late : {0, 2}) {
    CoreRig rig(/*realtime=*/true);
    rig.config.late_effort_cycles = late;
    auto& core = rig.make();
    for (int k = 0; k < 10; ++k) rig.cycle(k, 0.5);
    long long k = 10;
    for (; k < 40 && core.mode() == Mode::kRunning; ++k) {
      core.on_state(rig.state(k), rig.now(k));
      core.on_effort(rig.effort("a", k - 3, 0.5), rig.now(k));  // three cycles late, always
      core.step(rig.link(k));
    }
    EXPECT_EQ(k, 10 + rig.config.deadline_cycles) << "late_effort_cycles " << late;
    EXPECT_TRUE(
        rig.out.has_event("controller 'a' lost: none of its efforts forwarded for 5 cycles"))
        << rig.out.events_text();
  }
  // Within the bound it drives, three cycles behind, for as long as it answers.
  CoreRig rig(/*realtime=*/true);
  rig.config.late_effort_cycles = 3;
  auto& core = rig.make();
  for (int k = 0; k < 10; ++k) rig.cycle(k, 0.5);
  for (long long k = 10; k < 200; ++k) {  // from cycle 10 on, it falls three cycles behind
    core.on_state(rig.state(k), rig.now(k));
    if (k >= 13) core.on_effort(rig.effort("a", k - 3, 0.5), rig.now(k));
    core.step(rig.link(k));
    ASSERT_EQ(rig.last().seq(), static_cast<std::uint64_t>(std::max(9LL, k - 3)));
  }
  EXPECT_EQ(core.mode(), Mode::kRunning);
  EXPECT_EQ(rig.out.rejections.size(), 0u);
}

// A controlled stop's commands carry its own feedback for the drives (torque + PD): the stop
// law's gains and its profile's reference a horizon ahead — at rest here, where the stop starts
// from rest — so that a lost command does not leave a braking torque held; with pure-torque
// drives, none.
TEST(SupervisorCore, AStopsCommandsCarryItsOwnFeedbackForTheDrives) {
  for (const bool torque_pd : {true, false}) {
    CoreRig rig;
    rig.config.torque_pd = torque_pd;
    auto& core = rig.make();
    for (int k = 0; k < 10; ++k) rig.cycle(k, 0.5);
    ASSERT_TRUE(core.request(msg::VERB_STOP, "2", "test", rig.link(10)).ok);
    for (long long k = 10; k < 30; ++k) {
      core.on_state(rig.state(k), rig.now(k));
      core.step(rig.link(k));
      const msg::Command& c = rig.last();
      ASSERT_EQ(c.seq(), static_cast<std::uint64_t>(k));
      ASSERT_EQ(c.mode(), msg::MODE_RUN) << to_string(core.mode());
      for (int i = 0; i < rig.n; ++i) {
        if (torque_pd) {
          EXPECT_GT(c.kp()[i], 0.0) << i;
          EXPECT_GT(c.kd()[i], 0.0) << i;
          EXPECT_NEAR(c.qd_delta_h()[i], 0.0, 1e-9) << i;
          EXPECT_LT(c.tau_min()[i], c.tau()[i]) << "a box to run the feedback in";
        } else {
          EXPECT_EQ(c.kp()[i], 0.0);
          EXPECT_EQ(c.tau_min()[i], c.tau()[i]);
        }
      }
      EXPECT_EQ(c.horizon_s(), torque_pd ? rig.config.reference_horizon_s : 0.0);
    }
    EXPECT_NE(core.mode(), Mode::kRunning);
  }
}

// A trip latches: no effort is forwarded after it until a reset; and a reset is refused while
// the cause persists.
TEST(SupervisorCore, ATripLatchesUntilAResetThatTheCauseAllows) {
  CoreRig rig;
  auto& core = rig.make();
  rig.cycle(0, 0.5);
  auto e = rig.effort("a", 1, std::nan(""));
  core.on_state(rig.state(1), rig.now(1));
  core.on_effort(e, rig.now(1));
  core.step(rig.link(1));
  EXPECT_EQ(core.mode(), Mode::kStopped);
  EXPECT_EQ(core.stops().fault_cause(), "non_finite");
  for (int k = 2; k < 10; ++k) {
    rig.cycle(k, 0.5);
    EXPECT_EQ(rig.last().mode(), msg::MODE_TORQUE_OFF);
  }
  auto no_writers = rig.link(9);
  no_writers.effort_writers = 0;
  EXPECT_FALSE(core.request(msg::VERB_RESET, "", "test", no_writers).ok);
  EXPECT_TRUE(core.request(msg::VERB_RESET, "", "test", rig.link(9)).ok);
  rig.cycle(cycle_to_resume(rig, 10, 0.5), 0.5);
  EXPECT_EQ(rig.last().mode(), msg::MODE_RUN);
}

// The plant gone silent (killed: the simulated drives with it): no state for plant_timeout_s of
// wall time → an event, stopped with a fault, and the run is over (step() false).
TEST(SupervisorCore, APlantSilentForItsTimeoutIsLostAndTheRunIsOver) {
  CoreRig rig;
  rig.config.plant_timeout_s = 0.5;
  auto& core = rig.make();
  for (int k = 0; k < 10; ++k) rig.cycle(k, 0.5);
  auto link = rig.link(9);
  link.now_ns += 400'000'000;  // 0.4 s without a state: still there
  EXPECT_TRUE(core.step(link));
  EXPECT_EQ(core.mode(), Mode::kRunning);
  link.now_ns += 200'000'000;  // 0.6 s: lost
  EXPECT_FALSE(core.step(link));
  EXPECT_TRUE(core.done());
  EXPECT_EQ(core.mode(), Mode::kStopped);
  EXPECT_EQ(core.stops().fault_cause(), kPlantLost);
  const auto* lost = rig.out.first(msg::REASON_LIVELINESS_LOST, msg::STOP_CAT0);
  ASSERT_NE(lost, nullptr) << rig.out.events_text();
  EXPECT_NEAR(lost->value, 0.6, 1e-9);
  EXPECT_EQ(lost->limit, 0.5);
  EXPECT_EQ(lost->seq, 9u);
  const auto commands = rig.out.commands.size();
  rig.cycle(10, 0.5);  // a late state changes nothing: the run is over
  EXPECT_EQ(rig.out.commands.size(), commands);
}

TEST(SupervisorCore, BadConfigurationIsRefusedNamingTheField) {
  CoreRig rig;
  rig.config.sustained_saturation_s = 0.0;
  EXPECT_THROW(rig.make(), std::invalid_argument);
  rig.config.sustained_saturation_s = 0.2;
  rig.config.active = "nobody";
  EXPECT_THROW(rig.make(), std::invalid_argument);
  rig.config.active = "a";
  rig.config.failover = {"z"};
  EXPECT_THROW(rig.make(), std::invalid_argument);
  rig.config.failover = {"a"};  // the first active one: a standby once another drives (issue 30)
  EXPECT_NO_THROW(rig.make());
}

// Ten lockstep (or realtime) cycles with "a" active answering 0.5 and standby "b" 2.0.
void run_with_standby(CoreRig& rig, SupervisorCore& core) {
  for (int k = 0; k < 10; ++k) {
    core.on_effort(rig.effort("b", k, 2.0), rig.now(k));
    rig.cycle(k, 0.5);
  }
}

// Issue 13, failover: realtime, "a" active, standbys "c" (silent: never answered) then "b"
// (answers every state). "a" goes silent: after failover_after_cycles (3) unanswered states —
// long before the stop's watchdog (5) — the first *healthy* standby answering newer states, "b",
// takes over: an event naming both, no stop, and that very state's command is b's (no hand-over
// configured here: its own effort). The cell stays on "b": a's later efforts are shadows.
TEST(SupervisorCore, ALostControllerFailsOverToTheFirstHealthyStandby) {
  CoreRig rig(/*realtime=*/true);
  rig.config.controllers = {"a", "b", "c"};
  rig.config.failover = {"c", "b"};
  auto& core = rig.make();
  run_with_standby(rig, core);
  long long k = 10;
  for (; k < 40 && core.controllers().active_id() == "a"; ++k) {
    core.on_state(rig.state(k), rig.now(k));
    core.on_effort(rig.effort("b", k, 2.0), rig.now(k));
    core.step(rig.link(k));
  }
  EXPECT_EQ(k, 10 + rig.config.failover_after_cycles) << "at failover_after_cycles";
  EXPECT_EQ(core.controllers().active_id(), "b");
  EXPECT_EQ(core.mode(), Mode::kRunning);
  EXPECT_FALSE(core.stops().fault());
  EXPECT_EQ(core.counts().failovers, 1);
  ASSERT_NE(rig.out.first(msg::REASON_FAILOVER), nullptr) << rig.out.events_text();
  ASSERT_FALSE(rig.out.actives.empty());
  EXPECT_STREQ(rig.out.actives.back().controller_id().c_str(), "b");
  EXPECT_EQ(rig.out.actives.back().reason(), msg::REASON_FAILOVER);
  for (const auto& e : rig.out.events) {
    EXPECT_EQ(e.stop, msg::STOP_NONE) << e.text.data();
    if (std::string_view(e.text.data()).find("failover") != std::string_view::npos) {
      EXPECT_EQ(e.reason, msg::REASON_FAILOVER);
    }
  }
  ASSERT_EQ(rig.last().seq(), static_cast<std::uint64_t>(k - 1));
  EXPECT_DOUBLE_EQ(tau0(rig.last()), 2.0) << "the take-over state's command is b's";
  // "a" comes back: not forwarded (only an operator swaps back).
  for (; k < 60; ++k) {
    core.on_state(rig.state(k), rig.now(k));
    core.on_effort(rig.effort("a", k, 0.5), rig.now(k));
    core.on_effort(rig.effort("b", k, 2.0), rig.now(k));
    core.step(rig.link(k));
    EXPECT_DOUBLE_EQ(tau0(rig.last()), 2.0) << k;
  }
  EXPECT_EQ(core.controllers().active_id(), "b");
}

// … and with every standby silent, the lost controller is the configured stop, as without
// failover.
TEST(SupervisorCore, WithNoHealthyStandbyALostControllerIsTheConfiguredStop) {
  CoreRig rig(/*realtime=*/true);
  rig.config.failover = {"b"};
  rig.config.controllers = {"a", "b"};
  auto& core = rig.make();
  run_with_standby(rig, core);
  for (long long k = 10; k < 40 && core.mode() == Mode::kRunning; ++k) {
    core.on_state(rig.state(k), rig.now(k));  // b stopped answering too: not healthy
    core.step(rig.link(k));
  }
  EXPECT_NE(core.mode(), Mode::kRunning);
  EXPECT_TRUE(core.stops().fault());
  EXPECT_EQ(core.counts().failovers, 0);
  EXPECT_NE(rig.out.first(msg::REASON_LIVELINESS_LOST), nullptr) << rig.out.events_text();
  EXPECT_EQ(rig.out.first(msg::REASON_FAILOVER), nullptr) << rig.out.events_text();
}

// A non-finite effort of the active controller, with a healthy standby: rejected (on record,
// never applied) and the standby takes over at once — that state's command is the standby's —
// instead of the category-0 trip; in lockstep too. Without a standby: the trip, as before.
TEST(SupervisorCore, ANonFiniteEffortFailsOverInsteadOfATrip) {
  CoreRig rig(/*realtime=*/false);
  rig.config.failover = {"b"};
  rig.config.controllers = {"a", "b"};
  auto& core = rig.make();
  run_with_standby(rig, core);
  core.on_state(rig.state(10), rig.now(10));
  core.on_effort(rig.effort("b", 10, 2.0), rig.now(10));
  auto nan_effort = [](const CoreRig& r) {
    auto e = r.effort("a", 10, 0.5);
    e.tau()[1] = std::nan("");
    return e;
  };
  core.on_effort(nan_effort(rig), rig.now(10));
  core.step(rig.link(10));
  EXPECT_EQ(core.mode(), Mode::kRunning) << rig.out.events_text();
  EXPECT_EQ(core.controllers().active_id(), "b");
  EXPECT_EQ(rig.out.rejections_of("non_finite"), 1);
  ASSERT_EQ(rig.last().seq(), 10u);
  EXPECT_DOUBLE_EQ(tau0(rig.last()), 2.0);
  EXPECT_NE(rig.out.first(msg::REASON_FAILOVER), nullptr) << rig.out.events_text();
  ASSERT_FALSE(rig.out.actives.empty());
  EXPECT_STREQ(rig.out.actives.back().controller_id().c_str(), "b");
  for (int i = 0; i < rig.n; ++i) EXPECT_TRUE(std::isfinite(rig.last().tau()[i]));

  CoreRig alone(false);
  auto& core2 = alone.make();
  for (int k = 0; k < 10; ++k) alone.cycle(k, 0.5);
  core2.on_state(alone.state(10), alone.now(10));
  core2.on_effort(nan_effort(alone), alone.now(10));
  core2.step(alone.link(10));
  EXPECT_NE(core2.mode(), Mode::kRunning);
}

// Lockstep: the active controller's liveliness lost and as long a silence in wall time (the
// plant waits for its command) fails over; the waiting state is answered by the standby.
TEST(SupervisorCore, InLockstepALostLivelinessFailsOverAndTheWaitingStateIsAnswered) {
  CoreRig rig(/*realtime=*/false);
  rig.config.failover = {"b"};
  rig.config.controllers = {"a", "b"};
  auto& core = rig.make();
  run_with_standby(rig, core);
  core.on_state(rig.state(10), rig.now(10));
  core.on_effort(rig.effort("b", 10, 2.0), rig.now(10));
  core.step(rig.link(10));
  EXPECT_EQ(rig.out.commands.size(), 10u) << "state 10 waits for a";
  auto flagged = rig.link(10 + 2 * rig.config.deadline_cycles);
  flagged.liveliness_lost = 1;
  core.step(flagged);
  EXPECT_EQ(core.controllers().active_id(), "b");
  EXPECT_EQ(core.mode(), Mode::kRunning);
  ASSERT_EQ(rig.out.commands.size(), 11u);
  EXPECT_EQ(rig.last().seq(), 10u);
  EXPECT_DOUBLE_EQ(tau0(rig.last()), 2.0);
  // Announced to the cell: "b" drives from state 10, by failover.
  ASSERT_EQ(rig.out.actives.size(), 1u);
  EXPECT_STREQ(rig.out.actives[0].controller_id().c_str(), "b");
  EXPECT_EQ(rig.out.actives[0].seq(), 10u);
  EXPECT_EQ(rig.out.actives[0].reason(), msg::REASON_FAILOVER);
}

// Issue 13, lockstep determinism: a state's command leaves once the active controller and every
// standby in step have answered it, so that standbys see every state. A standby silent for
// standby_wait_s (wall time) falls out of step — an event; the command leaves without it — and is
// no failover candidate: a's loss is then the stop. Answering the current state again, it is in
// step again.
TEST(SupervisorCore, InLockstepACommandWaitsForEveryStandbyInStep) {
  CoreRig rig(/*realtime=*/false);
  rig.config.controllers = {"a", "b"};
  rig.config.failover = {"b"};
  rig.config.standby_wait_s = 0.5;
  auto& core = rig.make();
  run_with_standby(rig, core);
  ASSERT_EQ(rig.out.commands.size(), 10u);
  auto at = [&](long long k, double s) {
    auto l = rig.link(k);
    l.now_ns += static_cast<std::int64_t>(s * 1e9);
    return l;
  };
  rig.cycle(10, 0.5);  // b has not answered state 10: the command waits
  EXPECT_EQ(rig.out.commands.size(), 10u);
  core.step(at(10, 0.4));
  EXPECT_EQ(rig.out.commands.size(), 10u) << "within standby_wait_s";
  core.on_effort(rig.effort("b", 10, 2.0), rig.now(10) + 400'000'000);
  core.step(at(10, 0.4));
  ASSERT_EQ(rig.out.commands.size(), 11u) << "b answered: command 10 leaves";
  EXPECT_DOUBLE_EQ(tau0(rig.last()), 0.5);
  // b silent: after standby_wait_s the command leaves without it, and b is out of step.
  rig.cycle(11, 0.5);
  core.step(at(11, 0.6));
  ASSERT_EQ(rig.out.commands.size(), 12u);
  const auto* late = rig.out.first(msg::REASON_DEADLINE_MISSED, msg::STOP_NONE);
  ASSERT_NE(late, nullptr) << rig.out.events_text();
  EXPECT_EQ(late->value, 0.5);
  EXPECT_EQ(late->seq, 11u);
  rig.cycle(12, 0.5);  // not waited for any more
  EXPECT_EQ(rig.out.commands.size(), 13u);
  // b answers the current state again: in step, waited for.
  core.on_effort(rig.effort("b", 12, 2.0), rig.now(12));
  EXPECT_TRUE(rig.out.has_event("standby 'b' answers the current state again: in step"));
  rig.cycle(13, 0.5);
  EXPECT_EQ(rig.out.commands.size(), 13u) << "b is waited for again";
  core.on_effort(rig.effort("b", 13, 2.0), rig.now(13));
  core.step(rig.link(13));
  EXPECT_EQ(rig.out.commands.size(), 14u);
  // b dies, then a: b out of step is no standby; a's loss is the configured stop.
  rig.cycle(14, 0.5);
  core.step(at(14, 0.6));
  ASSERT_EQ(rig.out.commands.size(), 15u);
  core.on_state(rig.state(15), rig.now(15));
  core.step(rig.link(15));
  auto flagged = at(15, 0.5);
  flagged.liveliness_lost = 1;
  core.step(flagged);
  EXPECT_EQ(core.controllers().active_id(), "a");
  EXPECT_EQ(core.counts().failovers, 0);
  EXPECT_NE(core.mode(), Mode::kRunning);
  EXPECT_TRUE(core.stops().fault());
  EXPECT_NE(rig.out.first(msg::REASON_LIVELINESS_LOST), nullptr) << rig.out.events_text();
}

// A swap at a named cycle (pkmctl swap ID --at-cycle N) takes effect at that state, whenever the
// request came: command N is the new controller's (no hand-over here), announced from N on. A
// cycle already passed, or beyond the run, is refused.
TEST(SupervisorCore, ASwapAtANamedCycleTakesEffectAtThatState) {
  CoreRig rig(/*realtime=*/false, /*handover_s=*/0.0);
  rig.config.controllers = {"a", "b"};
  rig.config.samples = 100;
  auto& core = rig.make();
  run_with_standby(rig, core);
  auto reply = core.request(msg::VERB_SWAP, "b", "test", rig.link(9), 15);
  ASSERT_TRUE(reply.ok) << reply.message;
  EXPECT_EQ(reply.message, "swap to 'b' at cycle 15");
  EXPECT_EQ(core.controllers().scheduled_at(), 15);
  reply = core.request(msg::VERB_SWAP, "b", "test", rig.link(9), 5);
  EXPECT_FALSE(reply.ok);
  EXPECT_EQ(reply.message, "cycle 5 has passed (the plant is at cycle 9)");
  reply = core.request(msg::VERB_SWAP, "b", "test", rig.link(9), 100);
  EXPECT_FALSE(reply.ok);
  EXPECT_EQ(core.controllers().scheduled_at(), 15) << "a refused request leaves the schedule";
  for (long long k = 10; k < 20; ++k) {
    core.on_effort(rig.effort("b", k, 2.0), rig.now(k));
    rig.cycle(k, 0.5);
    ASSERT_EQ(rig.last().seq(), static_cast<std::uint64_t>(k));
    EXPECT_DOUBLE_EQ(tau0(rig.last()), k < 15 ? 0.5 : 2.0) << k;
  }
  EXPECT_EQ(core.controllers().active_id(), "b");
  EXPECT_EQ(core.controllers().scheduled_at(), -1);
  ASSERT_EQ(rig.out.actives.size(), 1u);
  EXPECT_EQ(rig.out.actives[0].seq(), 15u);
  EXPECT_EQ(rig.out.actives[0].reason(), msg::REASON_SWAP);
  const auto* swap = rig.out.first(msg::REASON_SWAP);
  ASSERT_NE(swap, nullptr) << rig.out.events_text();
  EXPECT_EQ(swap->seq, 15u);
  EXPECT_TRUE(rig.out.has_event("(scheduled by test)")) << "who scheduled it, for the reader";
}

}  // namespace
}  // namespace pkm::supervisor

namespace pkm::supervisor {
namespace {

// Found by the fuzz: a lockstep re-send of a state answered before a stop got that answer's
// torque again. A stop the plant has not seen yet must not be overtaken by the re-send.
TEST(SupervisorCore, AStateResentAfterAStopGetsTorqueOffNotTheOldCommand) {
  CoreRig rig;
  auto& core = rig.make();
  rig.cycle(0, 0.5);
  rig.cycle(1, 0.5);
  ASSERT_EQ(rig.last().mode(), msg::MODE_RUN);
  ASSERT_TRUE(core.request(msg::VERB_STOP, "0", "test", rig.link(1)).ok);
  core.on_state(rig.state(1), rig.now(1));  // the plant never got command 1: it re-sends
  core.step(rig.link(1));
  EXPECT_EQ(rig.last().seq(), 1u);
  EXPECT_EQ(rig.last().mode(), msg::MODE_TORQUE_OFF);
}

// Found by the fuzz: after a trip the checker's rate baseline was zero, so a category-1 stop's
// first effort was judged against zero instead of the effort the drives were applying (with a
// saturating rate limit: a drop to almost nothing in one cycle).
TEST(SupervisorCore, AStopAfterATripStartsFromTheAppliedEffort) {
  CoreRig rig;
  const double rate = 200.0;  // N·m/s
  rig.config.limits.effort_rate_max = JointVector::Constant(rig.n, rate);
  rig.config.limits.effort_action = Action::kTrip;
  auto& core = rig.make();
  const double limit = rig.robot.effort_limits()[0];
  double applied = 0.0;
  for (int k = 0; k < 400; ++k) {  // ramp up to a steady 0.5 N·m, within the rate limit
    applied = std::min(0.5, applied + 0.5 * rate * rig.config.dt);
    rig.cycle(k, applied);
  }
  ASSERT_DOUBLE_EQ(tau0(rig.last()), 0.5);
  rig.cycle(400, 2 * limit);  // an effort limit trip: category 1
  ASSERT_EQ(core.mode(), Mode::kStopping);
  const auto& first = rig.last();
  ASSERT_EQ(first.seq(), 400u);
  ASSERT_EQ(first.mode(), msg::MODE_RUN);
  for (int i = 0; i < rig.n; ++i)
    EXPECT_LE(std::abs(first.tau()[i] - rig.out.commands[399].tau()[i]),
              rate * rig.config.dt * (1 + 1e-9))
        << "actuator " << i;
}

// Found by the fuzz: a reset accepted before any torque-off command was sent forgot the rate
// baseline, though the drives were still applying the last effort.
TEST(SupervisorCore, AResetKeepsTheRateLimitFromWhatTheDrivesApply) {
  CoreRig rig;
  const double rate = 200.0;
  rig.config.limits.effort_rate_max = JointVector::Constant(rig.n, rate);
  auto& core = rig.make();
  rig.cycle(0, 0.0);
  ASSERT_TRUE(core.request(msg::VERB_STOP, "0", "test", rig.link(0)).ok);
  const auto reply = core.request(msg::VERB_RESET, "", "test", rig.link(0));
  ASSERT_TRUE(reply.ok) << reply.message;
  rig.cycle(1, 5.0);
  EXPECT_LE(std::abs(tau0(rig.last())), rate * rig.config.dt * (1 + 1e-9));
}

// Issue 26: each controller id answers from one writer. "a" answers from writer 1; from cycle 10
// on another writer (7) sends an in-limit effort under "a" for every state, before a's own: none
// of them is applied (every command is a's), each is on record as foreign_writer, and the events
// summarise them (at most one per 100 ms). Writer 1 gone, a new process's writer (2) is a's again.
TEST(SupervisorCore, AnotherWriterUnderTheActiveIdIsRefusedAndOnRecord) {
  CoreRig rig(/*realtime=*/false);
  auto& core = rig.make();
  constexpr std::uint64_t kOwn = 1, kIntruder = 7, kRestarted = 2;
  for (long long k = 0; k < 200; ++k) {
    core.on_state(rig.state(k), rig.now(k));
    if (k >= 10) core.on_effort(rig.effort("a", k, 1.5), rig.now(k), kIntruder);
    core.on_effort(rig.effort("a", k, 0.5), rig.now(k), kOwn);
    core.step(rig.link(k));
    ASSERT_DOUBLE_EQ(tau0(rig.last()), 0.5) << "an intruder's effort was applied at cycle " << k;
  }
  EXPECT_EQ(core.counts().foreign, 190);
  EXPECT_EQ(rig.out.rejections_of("foreign_writer"), 190);
  int events = 0;
  for (const auto& e : rig.out.events) events += e.reason == msg::REASON_FOREIGN_WRITER;
  const long long per_100ms = std::lround(0.1 / rig.config.dt);
  EXPECT_GE(events, 1);
  EXPECT_LE(events, 190 / per_100ms + 1) << rig.out.events_text();
  EXPECT_EQ(core.mode(), Mode::kRunning);
  EXPECT_EQ(core.writer_conflict().controller, -1) << "after the start it is no conflict";
  // The controller restarted: its old writer gone, the new one answers under "a".
  core.on_writer_gone(kOwn);
  for (long long k = 200; k < 210; ++k) {
    core.on_state(rig.state(k), rig.now(k));
    core.on_effort(rig.effort("a", k, 0.25), rig.now(k), kRestarted);
    core.step(rig.link(k));
  }
  EXPECT_DOUBLE_EQ(tau0(rig.last()), 0.25) << "the restarted controller drives again";
  EXPECT_EQ(core.counts().foreign, 190);
}

// Before the run two writers under one id are the gate's conflict: the cell does not start (the
// process names both participants), torque off and latched, every effort of either on record, a
// reset refused until one of them is gone; the binding stays with the first.
TEST(SupervisorCore, TwoWritersUnderOneIdBeforeTheRunAreAConflict) {
  CoreRig rig(/*realtime=*/false);
  auto& core = rig.make();
  core.on_state(rig.state(0), rig.now(0));
  core.on_effort(rig.effort("a", 0, 0.5), rig.now(0), 1);
  core.on_effort(rig.effort("a", 0, 0.5), rig.now(0), 9);
  EXPECT_EQ(core.writer_conflict().controller, 0);
  EXPECT_EQ(core.writer_conflict().first, 1u);
  EXPECT_EQ(core.writer_conflict().second, 9u);
  // The cell does not start: torque off, latched, on record, one event (a stop).
  EXPECT_EQ(core.mode(), Mode::kStopped);
  EXPECT_EQ(core.stops().fault_cause(), kWriterConflict);
  int stops = 0;
  for (const auto& e : rig.out.events)
    stops += e.reason == msg::REASON_FOREIGN_WRITER && e.stop == msg::STOP_CAT0;
  EXPECT_EQ(stops, 1) << rig.out.events_text();
  for (long long k = 0; k < 20; ++k) {
    core.on_state(rig.state(k), rig.now(k));
    core.on_effort(rig.effort("a", k, 0.5), rig.now(k), 1);
    core.on_effort(rig.effort("a", k, 0.5), rig.now(k), 9);
    core.step(rig.link(k));
    ASSERT_EQ(rig.last().mode(), msg::MODE_TORQUE_OFF) << "cycle " << k;
  }
  EXPECT_EQ(rig.out.rejections_of(kWriterConflict.data()), 21);
  for (const auto& e : rig.out.events) stops -= e.reason == msg::REASON_FOREIGN_WRITER;
  EXPECT_EQ(stops, 0) << "one event, not one per effort: " << rig.out.events_text();
  const auto refused = core.request(msg::VERB_RESET, "", "test", rig.link(20));
  EXPECT_FALSE(refused.ok);
  EXPECT_EQ(refused.message, "two writers under controller id 'a': one of them must go first");
  // The second writer gone: the conflict is over, a reset resumes with the first.
  core.on_writer_gone(9);
  EXPECT_EQ(core.writer_conflict().controller, -1);
  const auto reset = core.request(msg::VERB_RESET, "", "test", rig.link(20));
  EXPECT_TRUE(reset.ok) << reset.message;
}

}  // namespace
}  // namespace pkm::supervisor

namespace pkm::supervisor {
namespace {

// The gate holds the start (command 0) until every matched effort writer has spoken: a second
// writer under "a" that is slower than a's own still meets it there — the cell does not start —
// instead of being merely refused once the run has begun. A matched writer that never speaks
// holds the start for 2 s at most.
TEST(SupervisorCore, TheStartWaitsForEveryMatchedWriterToSpeak) {
  CoreRig rig(/*realtime=*/false);
  auto& core = rig.make();
  SupervisorLink three = rig.link(0);
  three.effort_writers = 2;  // a's own writer, and another
  core.on_state(rig.state(0), rig.now(0));
  core.on_effort(rig.effort("a", 0, 0.5), rig.now(0), 1);
  core.step(three);
  EXPECT_TRUE(rig.out.commands.empty()) << "started before the second writer spoke";
  core.on_effort(rig.effort("a", 0, 0.5), rig.now(0), 9);
  core.step(three);
  EXPECT_EQ(core.stops().fault_cause(), kWriterConflict);
  ASSERT_FALSE(rig.out.commands.empty());
  EXPECT_EQ(rig.out.commands.back().mode(), msg::MODE_TORQUE_OFF);

  CoreRig quiet(/*realtime=*/false);
  auto& started = quiet.make();
  started.on_state(quiet.state(0), quiet.now(0));
  started.on_effort(quiet.effort("a", 0, 0.5), quiet.now(0), 1);
  SupervisorLink link = quiet.link(0);
  link.effort_writers = 2;  // the other never speaks
  started.step(link);
  EXPECT_TRUE(quiet.out.commands.empty());
  link.now_ns = quiet.now(0) + 2'100'000'000;
  started.on_state(quiet.state(0), link.now_ns);  // the plant re-sends it while it waits
  started.step(link);
  ASSERT_FALSE(quiet.out.commands.empty()) << "a silent writer held the start for good";
  EXPECT_EQ(quiet.out.commands.back().mode(), msg::MODE_RUN);
}

}  // namespace
}  // namespace pkm::supervisor

namespace pkm::supervisor {
namespace {

// DDS Security: an id answers for its own identity only. "a"'s identity is key 0xa; an effort
// under "a" from a participant of another identity (key 0xb: another controller's stolen key) is
// refused and on record — also while "a"'s id is free (no writer bound yet), and without taking
// the binding — and one from a writer whose key is not known yet (0) as well: fail closed.
TEST(SupervisorCore, AnEffortUnderAnIdFromAnotherIdentityIsRefused) {
  CoreRig rig(/*realtime=*/false);
  rig.config.controller_keys = {0xa};
  auto& core = rig.make();
  core.on_state(rig.state(0), rig.now(0));
  core.on_effort(rig.effort("a", 0, 0.9), rig.now(0), 7, 0xb);
  core.on_effort(rig.effort("a", 0, 0.9), rig.now(0), 8, 0);
  core.step(rig.link(0));
  EXPECT_TRUE(rig.out.commands.empty()) << "an effort of another identity answered state 0";
  EXPECT_EQ(rig.out.rejections_of("foreign_identity"), 2);
  EXPECT_EQ(core.writer_conflict().controller, -1) << "refused before the binding";
  core.on_effort(rig.effort("a", 0, 0.5), rig.now(0), 1, 0xa);
  core.step(rig.link(0));
  ASSERT_FALSE(rig.out.commands.empty());
  EXPECT_DOUBLE_EQ(tau0(rig.last()), 0.5);
}

}  // namespace
}  // namespace pkm::supervisor

namespace pkm::supervisor {
namespace {

using testing::CoreRig;

int count_events(const CoreRig& rig, msg::EventReason reason, msg::StopCategory stop) {
  int n = 0;
  for (const auto& e : rig.out.events) n += e.reason == reason && e.stop == stop;
  return n;
}

// One cycle of a cell that is ending: `sigterm` (the supervisor's process) or the plant's state
// flag says so.
void ending_cycle(CoreRig& rig, long long k, bool sigterm) {
  auto& core = *rig.core;
  const std::uint32_t flags =
      msg::STATE_FLAG_TORQUE_ON | (sigterm ? 0u : std::uint32_t(msg::STATE_FLAG_SHUTDOWN));
  core.on_state(rig.state(k, flags), rig.now(k));
  core.on_effort(rig.effort("a", k, 0.5), rig.now(k));
  auto link = rig.link(k);
  link.shutdown = sigterm;
  core.step(link);
}

// Issue 29 item 4: the end of a cell — SIGTERM of the supervisor's process, or a plant whose
// process is ending — is a category 1 stop to rest, then torque off, on record; from then on
// torque-off commands say the cell is ending (the plant ends its run on one) and nothing moves
// again: no reset, no swap.
TEST(SupervisorCore, TheCellsEndIsACategory1StopToRestThenTorqueOff) {
  for (const bool sigterm : {true, false}) {
    SCOPED_TRACE(sigterm ? "SIGTERM" : "the plant's state");
    CoreRig rig;
    auto& core = rig.make();
    long long k = 0;
    for (; k < 10; ++k) rig.cycle(k, 0.5);
    ASSERT_EQ(core.mode(), Mode::kRunning);
    ending_cycle(rig, k++, sigterm);
    EXPECT_EQ(count_events(rig, msg::REASON_SHUTDOWN, msg::STOP_CAT1), 1);
    EXPECT_EQ(core.mode(), Mode::kStopping);
    EXPECT_TRUE(core.stops().ending());
    const auto reset = core.request(msg::VERB_RESET, "", "test", rig.link(k));
    EXPECT_FALSE(reset.ok);
    EXPECT_NE(reset.message.find("the cell is ending"), std::string::npos) << reset.message;
    EXPECT_FALSE(core.request(msg::VERB_SWAP, "a", "test", rig.link(k)).ok);
    std::size_t first_ending = 0;
    for (; k < 3000 && core.mode() != Mode::kStopped; ++k) ending_cycle(rig, k, sigterm);
    ASSERT_EQ(core.mode(), Mode::kStopped);
    ending_cycle(rig, k++, sigterm);  // standstill: torque off from the next state on
    for (std::size_t i = 0; i < rig.out.commands.size(); ++i)
      if (rig.out.commands[i].control() & msg::COMMAND_CONTROL_ENDING) {
        first_ending = i;
        break;
      }
    ASSERT_GT(first_ending, 10u);
    // Until torque off the stop's own commands (running, to rest); then torque off, ending.
    EXPECT_EQ(rig.out.commands[first_ending - 1].mode(), msg::MODE_RUN);
    for (std::size_t i = first_ending; i < rig.out.commands.size(); ++i) {
      EXPECT_EQ(rig.out.commands[i].mode(), msg::MODE_TORQUE_OFF);
      EXPECT_TRUE(rig.out.commands[i].control() & msg::COMMAND_CONTROL_ENDING);
    }
    ending_cycle(rig, k, sigterm);  // the end is asked once and said once
    EXPECT_EQ(count_events(rig, msg::REASON_SHUTDOWN, msg::STOP_CAT1), 1);
  }
}

// Already at rest (a stop before, torque off): the end is on record, and no new stop starts.
TEST(SupervisorCore, AnEndAtRestStartsNoStop) {
  CoreRig rig;
  auto& core = rig.make();
  for (long long k = 0; k < 5; ++k) rig.cycle(k, 0.5);
  ASSERT_TRUE(core.request(msg::VERB_STOP, "0", "test", rig.link(5)).ok);
  ending_cycle(rig, 5, true);
  EXPECT_EQ(count_events(rig, msg::REASON_SHUTDOWN, msg::STOP_NONE), 1);
  EXPECT_EQ(count_events(rig, msg::REASON_SHUTDOWN, msg::STOP_CAT1), 0);
  EXPECT_EQ(core.mode(), Mode::kStopped);
  EXPECT_EQ(rig.last().mode(), msg::MODE_TORQUE_OFF);
  EXPECT_TRUE(rig.last().control() & msg::COMMAND_CONTROL_ENDING);
}

// A hold (category 2: torque on, at rest) is no end: the end takes it to torque off through a
// category 1 stop.
TEST(SupervisorCore, AnEndDuringAHoldBecomesACategory1Stop) {
  CoreRig rig;
  auto& core = rig.make();
  long long k = 0;
  for (; k < 5; ++k) rig.cycle(k, 0.5);
  ASSERT_TRUE(core.request(msg::VERB_STOP, "2", "test", rig.link(k)).ok);
  for (; k < 3000 && core.mode() != Mode::kHolding; ++k) rig.cycle(k, 0.5);
  ASSERT_EQ(core.mode(), Mode::kHolding);
  ending_cycle(rig, k++, true);
  EXPECT_EQ(count_events(rig, msg::REASON_SHUTDOWN, msg::STOP_CAT1), 1);
  for (; k < 6000 && core.mode() != Mode::kStopped; ++k) ending_cycle(rig, k, true);
  EXPECT_EQ(core.mode(), Mode::kStopped);
  ending_cycle(rig, k, true);
  EXPECT_TRUE(rig.last().control() & msg::COMMAND_CONTROL_ENDING);
}

}  // namespace
}  // namespace pkm::supervisor
