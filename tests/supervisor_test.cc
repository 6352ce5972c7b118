// The safety supervisor proven by fault injection, through the real processes: a controller
// injects a fault (graph: node.inject), leaves the workspace, or the operator stops and resets;
// each must produce the configured reaction within the configured number of cycles, the
// recorded reason (the logger's MCAP), and — checked on the plant's own record — no commanded
// or applied effort outside the limits at any cycle. Lockstep: deterministic.
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "pkm/scenarios/scenario.h"
#include "pkm/supervisor/controlled_stop.h"
#include "pkm/trajectory/retimed_reference.h"
#include "supervisor_harness.h"

namespace {

using namespace pkm::cell::testing;

constexpr int kAt = 838;
// Lockstep runs an operator (pkmctl, ~0.5 s a request) acts on mid-run: capped, so that they
// last longer than the requests whatever the host's speed (15 001 cycles: ≥ 6 s).
const std::string kOperatorPace =
    "plant { lockstep_max_rate_hz: 2500 }";  // the cycle faults are injected at: the Delta at full
                                             // speed (1.18 m/s)

TEST(Supervisor, EffortTwiceTheLimitTripsACategory1StopToStandstill) {
  Cell cell("sup_effort2x", kData + "/small_delta_rt.pbtxt",
            "supervisor { effort_action: TRIP reaction { check: \"effort_limit\" stop: STOP_CAT1 } "
            "}",
            "kind: EFFORT_SCALE at_cycle: " + std::to_string(kAt) + " cycles: 100000 value: 2", 1);
  cell.start();
  cell.finish(60);
  const auto rows = cell.rows();
  const auto events = cell.events();
  ASSERT_GT(rows.size(), kAt + 200u) << cell.logs();
  const auto e = find_event(events, msg::REASON_EFFORT_LIMIT);
  ASSERT_TRUE(e) << describe(events) << cell.logs();
  EXPECT_EQ(e->seq(), static_cast<unsigned>(kAt));  // the very cycle
  EXPECT_EQ(e->stop(), msg::STOP_CAT1);
  EXPECT_NEAR(std::abs(e->value()), 2 * e->limit(), 1e-9 * e->limit());
  expect_within(rows, limits_of(cell));
  // Category 1: a controlled stop to standstill (as predicted from the speed at the trip), then
  // torque off.
  const double dt = 1.0 / 500;
  pkm::Xyza v0 = pkm::Xyza::Zero();
  for (int a = 0; a < 3; ++a) v0[a] = (rows[kAt].X[a] - rows[kAt - 1].X[a]) / dt;
  const pkm::supervisor::StopProfile profile(pkm::Xyza::Zero(), v0, pkm::Xyza::Zero(),
                                             pkm::supervisor::StopConfig{}.limits());
  const std::size_t off = first_torque_off(rows, kAt);
  ASSERT_LT(off, rows.size()) << "no torque off after the stop\n" << describe(events);
  const double stop_s = (off - kAt) * dt;
  double distance = 0;
  for (std::size_t k = kAt; k <= off; ++k) {
    double d = 0;
    for (int a = 0; a < 3; ++a) d += std::pow(rows[k].X[a] - rows[kAt].X[a], 2);
    distance = std::max(distance, std::sqrt(d));
  }
  std::printf(
      "[figure] category 1 from %.3f m/s: stopped in %.3f s (predicted %.3f s + window), "
      "%.1f mm (predicted %.1f mm)\n",
      v0.norm(), stop_s, profile.stopping_time_s(), 1e3 * distance,
      1e3 * profile.stopping_distance_m());
  // + the standstill confirmation window (50 cycles) and a margin
  EXPECT_LE(stop_s, profile.stopping_time_s() + 50 * dt + 0.1);
  EXPECT_LE(distance, profile.stopping_distance_m() + 0.005);
  EXPECT_LT(speed(rows, off, dt, 3), 0.02);
  for (std::size_t k = off; k < rows.size(); ++k) ASSERT_EQ(rows[k].mode, kTorqueOff) << k;
  EXPECT_TRUE(find_event(events, msg::REASON_NONE)) << describe(events);  // "standstill"
}

// The controlled stop's efforts pass the graph's checks too: with effort_max 3.4 N·m (the run
// peaks at 3.14 before the trip; the stop from full speed asks up to 3.76), the stop cannot be
// made within the limits, so it escalates to torque off; no command ever exceeds 3.4 N·m.
TEST(Supervisor, AStopEffortBeyondTheLimitsEscalatesToTorqueOff) {
  constexpr double kMax = 3.4;
  Cell cell("sup_stop_checked", kData + "/small_delta_rt.pbtxt",
            "supervisor { effort_max: " + std::to_string(kMax) +
                " effort_action: TRIP reaction { check: \"effort_limit\" stop: STOP_CAT1 } }",
            "kind: EFFORT_SCALE at_cycle: " + std::to_string(kAt) + " cycles: 1 value: 2", 20);
  cell.start();
  cell.finish(60);
  const auto rows = cell.rows();
  const auto events = cell.events();
  ASSERT_GT(rows.size(), kAt + 200u) << cell.logs();
  const auto trip = find_event(events, msg::REASON_EFFORT_LIMIT);
  ASSERT_TRUE(trip) << describe(events);
  EXPECT_EQ(trip->stop(), msg::STOP_CAT1);
  const auto escalated = find_event_text(events, "stopping effort fails effort_limit");
  ASSERT_TRUE(escalated) << describe(events);
  EXPECT_EQ(escalated->stop(), msg::STOP_CAT0);
  EXPECT_GT(escalated->seq(), trip->seq());
  EXPECT_EQ(first_torque_off(rows, kAt), static_cast<std::size_t>(escalated->seq()));
  double worst = 0;
  for (const auto& r : rows)
    for (double x : r.commanded) worst = std::max(worst, std::abs(x));
  std::printf("[figure] largest command %.3f N·m against the graph's %.1f\n", worst, kMax);
  EXPECT_LE(worst, kMax);
}

// `cell` run to its end: an effort NaN at cycle kAt was rejected — a category 0 stop at that very
// cycle, torque off from it on — and no command that reached the drives was NaN.
void expect_nan_rejected_at_kat(Cell& cell) {
  cell.start();
  cell.finish(60);
  const auto rows = cell.rows();
  const auto events = cell.events();
  ASSERT_GT(rows.size(), kAt + 10u) << cell.logs();
  const auto e = find_event(events, msg::REASON_NON_FINITE);
  ASSERT_TRUE(e) << describe(events);
  EXPECT_EQ(e->stop(), msg::STOP_CAT0);
  EXPECT_EQ(e->seq(), static_cast<unsigned>(kAt));
  EXPECT_EQ(first_torque_off(rows, 0), static_cast<std::size_t>(kAt));  // that very cycle
  for (std::size_t k = kAt; k < rows.size(); ++k) ASSERT_EQ(rows[k].mode, kTorqueOff) << k;
  for (const auto& r : rows)
    for (double c : r.commanded) ASSERT_TRUE(std::isfinite(c)) << "cycle " << r.k;
  expect_within(rows, limits_of(cell));
}

TEST(Supervisor, NanEffortIsRejectedAndTorqueIsOffAtOnce) {
  Cell cell("sup_nan", kData + "/small_delta_rt.pbtxt", "",
            "kind: NAN_EFFORT at_cycle: " + std::to_string(kAt) + " cycles: 1", 2);
  expect_nan_rejected_at_kat(cell);
}

// Issue 30: a plugin law that goes wrong is any law that goes wrong. The test plugin's PD returns
// NaN from a chosen time on (nan_after_s): the supervisor rejects that very effort and the torque
// goes off at once, as for a built-in law's NaN; no NaN reaches the drives.
TEST(Supervisor, APluginLawsNanIsRejectedAndTorqueIsOffAtOnce) {
  const std::string dir = test_dir("sup_plugin_nan_scenario");
  std::string text = read_text(kData + "/small_delta_rt.pbtxt");
  const auto controller = text.find("controller {");
  ASSERT_NE(controller, std::string::npos);
  text = text.substr(0, controller) +
         "controller { label: \"test PD\" law: \"test_pd\" plugin: \"" + PKM_TEST_LAWS +
         "\" parameter { name: \"kp\" value: 400 } parameter { name: \"kd\" value: 3 } "
         "parameter { name: \"nan_after_s\" value: " +
         std::to_string((kAt - 0.5) / 500.0) + " } }\n";
  std::ofstream(dir + "/plugin_nan.pbtxt") << text;
  Cell cell("sup_plugin_nan", dir + "/plugin_nan.pbtxt", "", "", 29);
  expect_nan_rejected_at_kat(cell);
}

// An effort for another robot (robot id) or of another size (actuator count) is never applied:
// a category-0 stop at that very cycle, and the rejection on record.
void expect_foreign_effort_stops(const std::string& name, double value, int slot) {
  Cell cell(name, kData + "/small_delta_rt.pbtxt", "",
            "kind: WRONG_ROBOT at_cycle: " + std::to_string(kAt) +
                " cycles: 1 value: " + std::to_string(value),
            slot);
  cell.start();
  cell.finish(60);
  const auto rows = cell.rows();
  const auto events = cell.events();
  ASSERT_GT(rows.size(), kAt + 10u) << cell.logs();
  const auto e = find_event(events, msg::REASON_WRONG_ROBOT);
  ASSERT_TRUE(e) << describe(events);
  EXPECT_EQ(e->stop(), msg::STOP_CAT0);
  // Judged against the newest state the supervisor has: kAt, or kAt − 1 when the effort came
  // before its state; either way the drives get no torque from cycle kAt on.
  EXPECT_GE(e->seq(), static_cast<unsigned>(kAt - 1));
  EXPECT_LE(e->seq(), static_cast<unsigned>(kAt));
  EXPECT_EQ(first_torque_off(rows, 0), static_cast<std::size_t>(kAt));
  int recorded = 0;
  for (const auto& x : cell.rejections())
    recorded += std::string_view(x.check().c_str()) == "wrong_robot" && x.seq() == kAt;
  EXPECT_EQ(recorded, 1);
  expect_within(rows, limits_of(cell));
}

TEST(Supervisor, AnEffortForAnotherRobotIsNeverApplied) {
  expect_foreign_effort_stops("sup_foreign_id", 0, 16);
}

TEST(Supervisor, AnEffortOfAnotherSizeIsNeverApplied) {
  expect_foreign_effort_stops("sup_foreign_size", 6, 17);
}

// An effort rejected for its rate (no stop configured) leaves the drives on the last command,
// and the next effort's rate is judged from that command, not from zero: the run goes on with
// one rejection (judged from zero, every later effort of ~0.9 N·m would break the 0.4 N·m per
// cycle limit and lockstep would stall on re-sent efforts).
TEST(Supervisor, AfterARejectedEffortTheRateIsJudgedFromTheAppliedCommand) {
  constexpr int kJump = 1500;  // |Γ| ≈ 0.9 N·m there, changing ≈ 0.04 N·m per cycle
  Cell cell("sup_rate_baseline", kData + "/small_delta_rt.pbtxt",
            "supervisor { effort_rate_max: 200 effort_rate_action: TRIP reaction { check: "
            "\"effort_rate\" stop: STOP_NONE } }",
            "kind: EFFORT_SCALE at_cycle: " + std::to_string(kJump) + " cycles: 1 value: 0.5", 19);
  cell.start();
  EXPECT_EQ(cell.finish(30), 0) << cell.logs();
  const auto rows = cell.rows();
  ASSERT_EQ(rows.size(), 3001u) << cell.logs();
  int rate = 0;
  for (const auto& x : cell.rejections()) {
    if (std::string_view(x.check().c_str()) != "effort_rate") continue;
    ++rate;
    EXPECT_EQ(x.seq(), static_cast<unsigned>(kJump));
  }
  EXPECT_EQ(rate, 1);
  for (const auto& r : rows) ASSERT_EQ(r.mode, 0) << "cycle " << r.k;
  expect_within(rows, limits_of(cell));
}

TEST(Supervisor, AnEffortBeyondTheLimitIsSaturatedWhenConfiguredSo) {
  Cell cell("sup_saturate", kData + "/small_delta_rt.pbtxt", "",
            "kind: EFFORT_SCALE at_cycle: " + std::to_string(kAt) + " cycles: 20 value: 2", 3);
  cell.start();
  EXPECT_EQ(cell.finish(60), 0) << cell.logs();
  const auto rows = cell.rows();
  const auto& limit = limits_of(cell);
  ASSERT_EQ(rows.size(), 3001u);
  for (int k = kAt; k < kAt + 20; ++k)
    for (int i = 0; i < cell.n; ++i) EXPECT_DOUBLE_EQ(std::abs(rows[k].commanded[i]), limit[i]);
  for (const auto& r : rows) ASSERT_EQ(r.mode, 0) << "cycle " << r.k;  // no stop
  const auto e = find_event(cell.events(), msg::REASON_EFFORT_LIMIT);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->stop(), msg::STOP_NONE);
  expect_within(rows, limit);
}

TEST(Supervisor, AnEffortForAnOldStateIsRejectedAndRecorded) {
  Cell cell("sup_seq", kData + "/small_delta_rt.pbtxt", "",
            "kind: OLD_SEQ at_cycle: " + std::to_string(kAt) + " cycles: 1 value: 3", 4);
  cell.start();
  EXPECT_EQ(cell.finish(60), 0) << cell.logs();
  const auto rows = cell.rows();
  ASSERT_EQ(rows.size(), 3001u);
  const auto events = cell.events();
  // (lockstep may also see a late re-sent effort now and then: the injected one claims kAt − 3.
  // It answers state kAt; the supervisor judges it against the newest state it has taken: kAt,
  // or kAt − 1 when the pass that took the effort had taken its states just before kAt came.)
  std::optional<msg::Event> e;
  for (const auto& x : events)
    if (x.reason() == msg::REASON_STALE_SEQ && x.value() == kAt - 3) e = x;
  ASSERT_TRUE(e) << describe(events);
  EXPECT_GE(e->seq(), static_cast<unsigned>(kAt - 1));
  EXPECT_LE(e->seq(), static_cast<unsigned>(kAt));
  EXPECT_EQ(e->stop(), msg::STOP_NONE);
  for (const auto& r : rows) ASSERT_EQ(r.mode, 0) << "cycle " << r.k;
  // On record by itself: the one stale effort of the run is the injected one (the controller's
  // re-sent answers to re-sent states are "repeated_seq", not stale).
  int stale = 0;
  for (const auto& x : cell.rejections()) {
    if (std::string_view(x.check().c_str()) != "stale_seq") continue;
    ++stale;
    EXPECT_EQ(x.seq(), static_cast<unsigned>(kAt - 3));
    EXPECT_STREQ(x.controller_id().c_str(), "c0");
    EXPECT_EQ(x.reason(), msg::REASON_STALE_SEQ);
  }
  EXPECT_EQ(stale, 1);
}

// A stale effort early in the run (as the start-up handshake used to produce: an answer to a
// re-sent state 0 judged at cycle 1) must not hide the next one: each rejection is recorded,
// and each raises an event when they are more than 100 ms apart.
TEST(Supervisor, AnEarlyStaleEffortHidesNoLaterRejection) {
  Cell cell("sup_seq2", kData + "/small_delta_rt.pbtxt", "",
            "kind: OLD_SEQ at_cycle: 3 every: " + std::to_string(kAt - 3) + " cycles: 2 value: 3",
            12);
  cell.start();
  EXPECT_EQ(cell.finish(60), 0) << cell.logs();
  const auto events = cell.events();
  std::vector<double> values;
  for (const auto& x : events)
    if (x.reason() == msg::REASON_STALE_SEQ) values.push_back(x.value());
  EXPECT_EQ(values, (std::vector<double>{0, kAt - 3})) << describe(events);
  std::vector<unsigned long long> claimed;
  for (const auto& x : cell.rejections())
    if (std::string_view(x.check().c_str()) == "stale_seq") claimed.push_back(x.seq());
  EXPECT_EQ(claimed, (std::vector<unsigned long long>{0, kAt - 3}));
}

// ‖(I − R)Γ‖ of every commanded effort at its cycle's pose.
double worst_internal_force(const Cell& cell, const std::vector<Row>& rows) {
  double worst = 0;
  pkm::JointMatrix R;
  for (const auto& r : rows) {
    pkm::PoseVector X(cell.m);
    for (int a = 0; a < cell.m; ++a) X[a] = r.X[a];
    const auto k = cell.robot.kinematics_from_pose(X, pkm::PoseVector::Zero(cell.m));
    cell.robot.internal_force_projector(k, R);
    pkm::JointVector tau(cell.n);
    for (int i = 0; i < cell.n; ++i) tau[i] = r.commanded[i];
    worst = std::max(worst, (tau - R * tau).norm());
  }
  return worst;
}

void expect_internal_force_trip(const std::string& scenario, double bound, int slot) {
  char extra[256];
  std::snprintf(extra, sizeof extra,
                "supervisor { internal_force_norm_max: %g reaction { check: \"internal_force\" "
                "stop: STOP_CAT1 } }",
                bound);
  Cell cell("sup_internal_" + std::to_string(slot), scenario, extra,
            "kind: INTERNAL_FORCE at_cycle: " + std::to_string(kAt) +
                " cycles: 5 value: " + std::to_string(10 * bound),
            slot);
  cell.start();
  cell.finish(90);
  const auto rows = cell.rows();
  const auto events = cell.events();
  ASSERT_GT(rows.size(), kAt + 100u) << cell.logs();
  const auto e = find_event(events, msg::REASON_INTERNAL_FORCE);
  ASSERT_TRUE(e) << describe(events) << cell.logs();
  EXPECT_EQ(e->seq(), static_cast<unsigned>(kAt));
  EXPECT_EQ(e->stop(), msg::STOP_CAT1);
  EXPECT_NEAR(e->value(), 10 * bound, 0.05 * bound);  // the spike, measured by the supervisor
  const double worst = worst_internal_force(cell, rows);
  std::printf("[figure] %s: largest ‖(I − R)Γ‖ commanded %.3g (bound %g)\n",
              cell.robot.name().c_str(), worst, bound);
  EXPECT_LE(worst, bound);
  expect_within(rows, limits_of(cell));
  EXPECT_LT(first_torque_off(rows, kAt), rows.size()) << describe(events);
}

TEST(Supervisor, InternalForceSpikeOnDualVTrips) {
  expect_internal_force_trip(kData + "/small_dual_v_ct.pbtxt", 0.5, 5);
}

TEST(Supervisor, InternalForceSpikeOnArrowTrips) {
  expect_internal_force_trip(kData + "/small_arrow.pbtxt", 20.0, 6);
}

TEST(Supervisor, LeavingTheWorkspaceStopsAndAResetIsRefusedWhileOutside) {
  Cell cell("sup_workspace", kData + "/small_delta_long.pbtxt",
            "supervisor { workspace { box_min: [-0.3, -0.3, -0.6] box_max: [0.03, 0.3, -0.2] } "
            "reaction { check: \"workspace\" stop: STOP_CAT1 } } " +
                kOperatorPace,
            "", 7);
  cell.start();
  ASSERT_TRUE(wait_for_supervisor(cell, "fault", 20)) << cell.logs();
  int status = -1;
  const std::string refused = pkmctl("reset --graph " + cell.graph, &status);
  EXPECT_EQ(status, 1) << refused;
  EXPECT_NE(refused.find("cause persists: workspace"), std::string::npos) << refused;
  cell.finish(60);
  const auto rows = cell.rows();
  const auto events = cell.events();
  std::size_t outside = 0;
  while (outside < rows.size() && rows[outside].X[0] <= 0.03) ++outside;
  ASSERT_LT(outside, rows.size());
  const auto e = find_event(events, msg::REASON_WORKSPACE_LIMIT);
  ASSERT_TRUE(e) << describe(events);
  EXPECT_EQ(e->seq(), outside);  // the first cycle outside the box
  EXPECT_EQ(e->stop(), msg::STOP_CAT1);
  EXPECT_NEAR(e->value(), rows[outside].X[0], 1e-12);
  EXPECT_EQ(e->limit(), 0.03);
  EXPECT_LT(first_torque_off(rows, outside), outside + 250) << describe(events);  // ≤ 0.5 s
  expect_within(rows, limits_of(cell));
}

std::map<std::uint64_t, std::vector<double>> recorded_efforts(const std::string& mcap,
                                                              const std::string& id, int n);

// A hand-over starting at cycle k1 (the supervisor's, as Controller::hand_over): command(k1) is
// command(k1 − 1) (to rounding), then command(k) − Γ(k) = (command(k1 − 1) − Γ(k1))·exp(−(k −
// k1)·dt/τ) for the new source's efforts Γ, over `cycles` cycles (those the recording has).
struct HandOverCheck {
  int mismatches = 0, checked = 0;
  double initial_offset = 0;  // the largest |command(k1 − 1) − Γ(k1)|
  std::string first;          // the first mismatch, described
};
HandOverCheck check_hand_over(const std::vector<Row>& rows,
                              const std::map<std::uint64_t, std::vector<double>>& efforts,
                              long long k1, double dt, double tau, int cycles) {
  HandOverCheck c;
  const auto first = efforts.find(static_cast<std::uint64_t>(k1));
  if (k1 < 1 || k1 + cycles > static_cast<long long>(rows.size()) || first == efforts.end()) {
    c.mismatches = 1;
    return c;
  }
  // (Γ + (applied − Γ) is `applied` to rounding, as in Controller::hand_over.)
  for (std::size_t i = 0; i < rows[k1].commanded.size(); ++i)
    if (std::abs(rows[k1].commanded[i] - rows[k1 - 1].commanded[i]) >
            1e-12 * (1 + std::abs(rows[k1 - 1].commanded[i])) &&
        c.mismatches++ == 0)
      c.first = "command(" + std::to_string(k1) + ") is not command(k1 - 1), actuator " +
                std::to_string(i);
  for (long long k = k1; k < k1 + cycles; ++k) {
    const auto e = efforts.find(static_cast<std::uint64_t>(k));
    if (e == efforts.end()) continue;  // the recorder may miss a sample
    const double decay = std::exp(-static_cast<double>(k - k1) * dt / tau);
    for (std::size_t i = 0; i < e->second.size(); ++i) {
      const double offset0 = rows[k1 - 1].commanded[i] - first->second[i];
      c.initial_offset = std::max(c.initial_offset, std::abs(offset0));
      const double error = rows[k].commanded[i] - e->second[i] - offset0 * decay;
      if (std::abs(error) > 1e-9 && c.mismatches++ == 0)
        c.first = "cycle " + std::to_string(k) + " actuator " + std::to_string(i) + ": off by " +
                  std::to_string(error) + " (command " + std::to_string(rows[k].commanded[i]) + ")";
    }
    ++c.checked;
  }
  return c;
}

// A category-2 hold is monitored: one that drifts beyond its bound (here 0.1 µm: the held Delta
// creeps by a few µm) goes to torque off, with an event naming the drift.
TEST(Supervisor, AHoldThatDriftsBeyondItsBoundGoesToTorqueOff) {
  Cell cell("sup_hold_drift", kData + "/small_delta_long.pbtxt",
            kOperatorPace + " supervisor { controlled_stop { hold_drift_max_m: 1e-7 } }", "", 23);
  ASSERT_TRUE(operator_stop(cell, 2));
  cell.finish(60);
  const auto rows = cell.rows();
  const auto events = cell.events();
  const auto held = find_event_text(events, ": holding");
  const auto drifted = find_event_text(events, "the hold drifted");
  ASSERT_TRUE(held && drifted) << describe(events) << cell.logs();
  EXPECT_EQ(drifted->stop(), msg::STOP_CAT0);
  EXPECT_GT(drifted->value(), 1e-7);
  EXPECT_GE(drifted->seq(), held->seq());
  EXPECT_EQ(first_torque_off(rows, held->seq()), static_cast<std::size_t>(drifted->seq()));
  expect_within(rows, limits_of(cell));
}

// Only the supervisor commands the drives: a second command writer on the topic (here a second
// supervisor process of the same graph, whose commands pass the plant's seq and robot filter)
// and the drives go torque-off at once, latched for the rest of the run.
TEST(Supervisor, ASecondCommandWriterTurnsTheTorqueOff) {
  Cell cell("sup_two_writers", kData + "/small_delta_long.pbtxt", kOperatorPace, "", 15);
  cell.start();
  ASSERT_TRUE(wait_for_supervisor(cell, "running", 20)) << cell.logs();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  Process intruder(cell.node("supervisor"), cell.dir + "/intruder.log");
  cell.finish(60);
  intruder.signal(SIGKILL);
  intruder.wait();
  const auto rows = cell.rows();
  const auto events = cell.events();
  const auto e = find_event_text(events, "command writers matched");
  ASSERT_TRUE(e) << describe(events) << cell.logs();
  EXPECT_STREQ(e->node().c_str(), "plant_server");
  EXPECT_EQ(e->stop(), msg::STOP_CAT0);
  ASSERT_LT(e->seq() + 10, rows.size());
  for (std::size_t k = e->seq(); k < rows.size(); ++k)
    for (double x : rows[k].applied) ASSERT_EQ(x, 0.0) << "torque at cycle " << k;
  expect_within(rows, limits_of(cell));
}

// A stop request's argument is the category, 0, 1 or 2: anything else is refused and stops
// nothing (an "x" used to parse as category 0: torque off).
TEST(Supervisor, AStopRequestWithABadCategoryIsRefused) {
  Cell cell("sup_bad_stop", kData + "/small_delta_long.pbtxt", kOperatorPace, "", 21);
  cell.start();
  ASSERT_TRUE(wait_for_supervisor(cell, "running", 20)) << cell.logs();
  for (const char* bad : {"x", "12", "-1", "1x"}) {
    const auto reply = raw_request(cell, msg::VERB_STOP, bad);
    ASSERT_TRUE(reply) << bad;
    EXPECT_FALSE(reply->ok()) << bad << ": " << reply->message().c_str();
    EXPECT_NE(std::string(reply->message().c_str()).find("stop category must be 0, 1 or 2"),
              std::string::npos)
        << reply->message().c_str();
  }
  EXPECT_TRUE(wait_for_supervisor(cell, "running", 1)) << cell.logs();
  EXPECT_EQ(cell.finish(60), 0) << cell.logs();
  for (const auto& e : cell.events()) EXPECT_EQ(e.stop(), msg::STOP_NONE) << e.text().c_str();
}

TEST(Supervisor, OperatorCategory2StopHoldsThePoseUntilReset) {
  Cell cell("sup_operator", kData + "/small_delta_long.pbtxt", kOperatorPace, "", 8);
  ASSERT_TRUE(operator_stop(cell, 2));
  int status = -1;
  const std::string reset = operator_reset(cell, "holding", status, 700);
  EXPECT_EQ(status, 0) << reset;
  EXPECT_NE(reset.find("resuming at cycle"), std::string::npos) << reset;
  EXPECT_EQ(cell.finish(60), 0) << cell.logs();
  const auto rows = cell.rows();
  const auto events = cell.events();
  const auto held = find_event_text(events, ": holding");
  const auto back = find_event_text(events, "running (segment 1)");  // the resume cycle
  ASSERT_TRUE(held && back) << describe(events);
  ASSERT_LT(held->seq(), back->seq());
  double drift = 0;
  for (auto k = held->seq(); k < back->seq(); ++k) {
    double d = 0;
    for (int a = 0; a < 3; ++a) d += std::pow(rows[k].X[a] - rows[held->seq()].X[a], 2);
    drift = std::max(drift, std::sqrt(d));
  }
  std::printf("[figure] category 2: held %llu cycles, drift %.3f mm\n",
              static_cast<unsigned long long>(back->seq() - held->seq()), 1e3 * drift);
  EXPECT_GT(back->seq() - held->seq(), 50u);
  EXPECT_LT(drift, 0.5e-3);
  // Resumed bumplessly: the controller takes over from the holding effort (the supervisor's
  // hand-over, τ = 0.05 s), at the resume cycle or the next (if that one was answered already),
  // for 20 cycles.
  const auto controller = recorded_efforts(cell.dir + "/run.mcap", "c0", cell.n);
  const std::size_t off = first_torque_off(rows, back->seq());
  HandOverCheck resume;
  int window = 0;
  for (long long k1 :
       {static_cast<long long>(back->seq()), static_cast<long long>(back->seq()) + 1}) {
    window = static_cast<int>(std::min<long long>(20, static_cast<long long>(off) - k1));
    if (window < 1) break;
    if (resume = check_hand_over(rows, controller, k1, 1.0 / 500, 0.05, window);
        resume.mismatches == 0)
      break;
  }
  EXPECT_EQ(resume.mismatches, 0) << "the resume at cycle " << back->seq()
                                  << " is not bumpless: " << resume.first;
  EXPECT_GE(resume.checked, window == 20 ? 10 : 1);
  std::printf("[figure] resume: holding effort handed over, initial offset %.3f N·m\n",
              resume.initial_offset);
  // Power on throughout the hold, up to the reset.
  for (const auto& r : rows) {
    if (r.k > static_cast<long long>(back->seq())) break;
    ASSERT_EQ(r.mode, 0) << "cycle " << r.k;
  }
  // The reference re-enters from the held pose (defect 6): the resume trips nothing. (Before,
  // the controller resumed on a reference that had moved on while the robot held, and tripped.)
  EXPECT_EQ(off, rows.size()) << "torque off at cycle " << off << " after the resume\n"
                              << describe(events);
  expect_within(rows, limits_of(cell));
}

// The reference the controllers were given, by index, from the logger's recording: the newest
// segment's setpoint of each index (a reset re-streams the indices from its resume cycle on).
struct RecordedReference {
  struct Sample {
    std::uint32_t segment = 0;
    pkm::Xyza xd, xd_dot;  // offsets from home, and their rate
  };
  std::map<std::uint64_t, Sample> by_index;
  pkm::Xyza at(std::uint64_t k) const { return by_index.at(k).xd; }
};
RecordedReference recorded_reference(const std::string& mcap) {
  RecordedReference out;
  const auto c = pkm::recording::read_mcap(mcap);
  for (const auto& m : c.messages) {
    if (!c.channels.at(m.channel_id).topic.ends_with("/setpoint")) continue;
    msg::SetpointBatch batch;
    if (!pkm::runtime::deserialize(m.data.data(), m.data.size(), batch)) continue;
    for (std::uint32_t i = 0; i < std::min<std::uint32_t>(batch.count(), msg::MAX_SETPOINT_BATCH);
         ++i) {
      const auto& sp = batch.samples()[i];
      auto [it, fresh] = out.by_index.try_emplace(sp.index());
      if (!fresh && sp.segment() < it->second.segment) continue;
      it->second.segment = sp.segment();
      for (int a = 0; a < 4; ++a)
        it->second.xd[a] = sp.xd()[a], it->second.xd_dot[a] = sp.xd_dot()[a];
    }
  }
  return out;
}

// Defect 6: a reset re-times the reference. A category-1 stop mid-motion brings the Delta to
// standstill and torque off while the trajectory's time runs on; the reset is announced as a
// resume: torque stays off to its cycle, then the motion re-enters from where the robot stands
// (a quintic from rest, 1 s, onto the standstill that began the interrupted pick or place) with
// the law restarted. Before the fix the controller resumed on a reference that had moved on by
// the whole stop (seen on the old code: a first command of 8.4 N·m after the reset, the largest
// before the stop 3.1, and the platform thrown 86 mm in 0.1 s).
TEST(Supervisor, AResetReEntersTheMotionFromWhereTheRobotStands) {
  Cell cell("sup_resume", kData + "/small_delta_long.pbtxt",
            kOperatorPace + " supervisor { resume { lead_s: 0.2 reentry_s: 1 } }", "", 25);
  ASSERT_TRUE(operator_stop(cell, 1));
  int status = -1;
  const std::string reset = operator_reset(cell, "stopped", status);
  EXPECT_EQ(status, 0) << reset;
  EXPECT_NE(reset.find("resuming at cycle"), std::string::npos) << reset;
  EXPECT_EQ(cell.finish(60), 0) << cell.logs();
  const auto rows = cell.rows();
  const auto events = cell.events();
  const auto stopped = find_event(events, msg::REASON_OPERATOR_STOP);
  const auto accepted = find_event_text(events, "the reference re-enters");
  const auto running = find_event_text(events, "running (segment 1)");
  ASSERT_TRUE(stopped && accepted && running) << describe(events);
  const auto S = static_cast<long long>(stopped->seq()),
             c = static_cast<long long>(accepted->seq()),
             R = static_cast<long long>(running->seq());
  EXPECT_EQ(R, c + 100) << "lead 0.2 s at 500 Hz";
  ASSERT_LT(R + 1000, static_cast<long long>(rows.size())) << "the re-entry fits in the run";
  // Torque off up to the resume cycle, the controller's commands from it to the end: no stop.
  for (long long k = c; k < R; ++k) ASSERT_EQ(rows[k].mode, msg::MODE_TORQUE_OFF) << k;
  for (long long k = R; k < static_cast<long long>(rows.size()); ++k)
    ASSERT_EQ(rows[k].mode, msg::MODE_RUN) << "cycle " << k << "\n" << describe(events);
  for (const auto& e : events)  // after the stop and its standstill: none
    EXPECT_FALSE(static_cast<long long>(e.seq()) > c && e.stop() != msg::STOP_NONE)
        << describe(events);
  // The re-timed reference: from the robot's pose at rest at the resume cycle, onto the paused
  // point after the re-entry, then the paused motion.
  const auto reference = recorded_reference(cell.dir + "/run.mcap");
  auto error_mm = [&](long long k) {
    const auto X_d = cell.robot.pose_from_offset(reference.at(static_cast<std::uint64_t>(k)));
    double e = 0;
    for (int a = 0; a < 3; ++a) e += std::pow(rows[k].X[a] - X_d[a], 2);
    return 1e3 * std::sqrt(e);
  };
  ASSERT_EQ(reference.by_index.at(static_cast<std::uint64_t>(R)).segment, 1u);
  ASSERT_EQ(reference.by_index.at(static_cast<std::uint64_t>(R - 1)).segment, 0u);
  EXPECT_LT(error_mm(R), 0.05) << "the re-entry starts where the robot stands";
  // The re-entry ends on the standstill before the stop (a pick or place rests every 0.6 s at
  // 500 Hz: within 300 cycles), at rest.
  const auto& end = reference.by_index.at(static_cast<std::uint64_t>(R + 500));
  long long rest = S;
  while (rest > S - 300 && (reference.at(static_cast<std::uint64_t>(rest)) - end.xd).norm() > 1e-9)
    --rest;
  EXPECT_GT(rest, S - 300) << "the re-entry does not end on the reference before the stop";
  // At a standstill as RetimedReference defines it (C² onto the paused motion's last standstill):
  // exactly at rest in a dwell, or below kStandstillSpeed when the stop came in the last cycles of
  // a move (seen in the clean-clone suite: paused at 1349, a cycle before a dwell, 4.7e-4 m/s).
  EXPECT_LT(end.xd_dot.norm(), pkm::trajectory::RetimedReference::kStandstillSpeed);
  // Tracking as before the stop: the RMS error over the second after the re-entry against the
  // second before the stop, and the largest error during the re-entry.
  auto rms = [&](long long from, long long to) {
    double sum = 0;
    for (long long k = from; k < to; ++k) sum += std::pow(error_mm(k), 2);
    return std::sqrt(sum / static_cast<double>(to - from));
  };
  const double before = rms(std::max(1LL, S - 500), S), after = rms(R + 500, R + 1000);
  double during = 0;
  for (long long k = R; k < R + 500; ++k) during = std::max(during, error_mm(k));
  std::printf(
      "[figure] resume: stopped at %lld, reset at %lld, resumed at %lld; RMS error %.3f mm "
      "before the stop, %.3f mm after the re-entry; largest during it %.3f mm\n",
      S, c, R, before, after, during);
  EXPECT_LT(after, 2 * before + 0.05);
  EXPECT_LT(during, 5.0);
  // The re-entry is gentler than the motion: no effort beyond the largest before the stop (the
  // old code's first command after the reset was 8.4 N·m against 3.1 N·m at most before).
  auto largest_effort = [&](long long from, long long to) {
    double largest = 0;
    for (long long k = from; k < to; ++k)
      for (double x : rows[k].commanded) largest = std::max(largest, std::abs(x));
    return largest;
  };
  const double effort_before = largest_effort(1, S), effort_reentry = largest_effort(R, R + 500);
  std::printf(
      "[figure] resume: largest effort %.2f N·m before the stop, %.2f N·m in the re-entry\n",
      effort_before, effort_reentry);
  EXPECT_LE(effort_reentry, effort_before);
  expect_within(rows, limits_of(cell));
}

// The efforts one controller sent, by seq, from the logger's recording.
std::map<std::uint64_t, std::vector<double>> recorded_efforts(const std::string& mcap,
                                                              const std::string& id, int n) {
  std::map<std::uint64_t, std::vector<double>> out;
  const auto c = pkm::recording::read_mcap(mcap);
  for (const auto& m : c.messages) {
    if (!c.channels.at(m.channel_id).topic.ends_with("effort")) continue;
    msg::Effort e;
    if (!pkm::runtime::deserialize(m.data.data(), m.data.size(), e) ||
        id != e.controller_id().c_str() || !e.ready())
      continue;
    out[e.seq()] = std::vector<double>(e.tau().begin(), e.tau().begin() + n);
  }
  return out;
}

// The states a node reported, in order (its statuses in the logger's recording; repeats of the
// same state folded).
std::vector<msg::NodeState> reported_states(const std::string& mcap, const std::string& node) {
  std::vector<msg::NodeState> out;
  for (const auto& s : recorded<msg::NodeStatus>(mcap, "status"))
    if (node == s.node().c_str() && (out.empty() || out.back() != s.state()))
      out.push_back(s.state());
  return out;
}

bool reported(const std::vector<msg::NodeState>& states, msg::NodeState first,
              msg::NodeState then) {
  const auto f = std::find(states.begin(), states.end(), first);
  return f != states.end() && std::find(f, states.end(), then) != states.end();
}

// A hot swap while the robot moves (lockstep): two controllers answer every state (the graph's
// active one and a standby of other gains); `pkmctl swap soft --at-cycle N`, asked before the
// run starts, makes the standby active from state N on — the same cycle in every run.
constexpr long long kSwapAt = 4000;
struct SwapRun {
  std::vector<Row> rows;
  std::map<std::uint64_t, std::vector<double>> stiff, soft;  // each controller's efforts
  long long at = -1;                                         // the swap's cycle
  long long back_at = -1;                                    // the swap back's, when asked
};

// What run_swap runs: the scenario (its controller 0 is "stiff", 1 "soft") and, when > 0, the
// cycle of a swap back to stiff.
struct SwapPlan {
  std::string scenario = kData + "/small_delta_swap.pbtxt";
  long long back_at = 0;
  std::string pace = kOperatorPace;  // the lockstep's cycles per second
};

// The nodes of a cell with two controllers: "stiff" (active) and the standby "soft".
const std::string kStiffAndSoft =
    "node { name: \"trajectory\" kind: TRAJECTORY }\n"
    "node { name: \"ctrl.stiff\" kind: CONTROLLER controller: 0 controller_id: \"stiff\" }\n"
    "node { name: \"ctrl.soft\" kind: CONTROLLER controller: 1 controller_id: \"soft\" }\n"
    "node { name: \"supervisor\" kind: SUPERVISOR }\n"
    "node { name: \"logger\" kind: LOGGER }\n"
    "node { name: \"plant_server\" kind: PLANT_SERVER }\n"
    "active_controller: \"stiff\"\n";

// The nodes of a kStiffAndSoft graph as processes, appended to `cell`: the logger records to
// DIR/run.mcap, the plant to DIR/plant.csv.
void start_stiff_and_soft(std::vector<Process>& cell, const std::string& graph,
                          const std::string& dir) {
  for (const auto& [node, program] :
       std::vector<std::pair<std::string, std::string>>{{"supervisor", "supervisor"},
                                                        {"trajectory", "trajectory"},
                                                        {"ctrl.stiff", "controller"},
                                                        {"ctrl.soft", "controller"},
                                                        {"logger", "logger"},
                                                        {"plant_server", "plant_server"}})
    cell.push_back(node_process(graph, dir, node, program,
                                program == "logger"         ? " --record " + dir + "/run.mcap"
                                : program == "plant_server" ? " --record " + dir + "/plant.csv"
                                                            : ""));
}

// `composed`: that controller ("ctrl.stiff" or "ctrl.soft") runs in one process with the plant
// and the supervisor (drive_loop), the other alone.
SwapRun run_swap(const std::string& name, int slot, const std::string& supervisor,
                 const std::string& composed = {}, const SwapPlan& plan = {}) {
  const std::string dir = test_dir(name);
  const auto robot = pkm::robots::make_robot("delta");
  const int n = robot.num_actuators(), m = robot.num_dof();
  const std::string graph = write_graph(
      dir, plan.scenario, private_domain(slot), name + "/",
      kStiffAndSoft + plan.pace + "\n" + supervisor +
          (composed.empty() ? std::string()
                            : "\nprocess { name: \"drive_loop\" node: [\"plant_server\", "
                              "\"supervisor\", \"" +
                                  composed + "\"] }\n"));
  auto node = [&](const std::string& node_name, const std::string& program,
                  const std::string& extra) {
    return node_process(graph, dir, node_name, program, extra);
  };
  std::vector<Process> nodes;
  nodes.push_back(node("trajectory", "trajectory", ""));
  for (const char* c : {"ctrl.stiff", "ctrl.soft"})
    if (composed != c) nodes.push_back(node(c, "controller", ""));
  nodes.push_back(node("logger", "logger", " --record " + dir + "/run.mcap"));
  if (composed.empty()) {
    nodes.push_back(node("supervisor", "supervisor", ""));
    nodes.push_back(node("plant_server", "plant_server", " --record " + dir + "/plant.csv"));
  } else {
    nodes.push_back(drive_loop_process(graph, dir));
  }
  // A swap to a controller that is not in the graph is refused, before anything moves.
  int status = -1;
  std::string out;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  do {  // once the supervisor answers
    out = pkmctl("swap nobody --graph " + graph, &status);
  } while (out.find("no controller 'nobody'") == std::string::npos &&
           std::chrono::steady_clock::now() < until);
  EXPECT_NE(status, 0) << out;
  EXPECT_NE(out.find("no controller 'nobody' in the graph"), std::string::npos) << out;
  // The swap, at a named cycle mid-run: accepted now, carried out at that state.
  out = pkmctl("swap soft --at-cycle " + std::to_string(kSwapAt) + " --graph " + graph, &status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_NE(out.find("swap to 'soft' at cycle " + std::to_string(kSwapAt)), std::string::npos)
      << out;
  if (plan.back_at > 0) {
    // The supervisor holds one swap to come: the swap back is asked once the first is done.
    bool swapped = false;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (!swapped && std::chrono::steady_clock::now() < give_up) {
      swapped = pkmctl("status --json --node supervisor --graph " + graph).find("active=soft") !=
                std::string::npos;
      if (!swapped) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    EXPECT_TRUE(swapped) << "the swap to soft was not seen";
    out = pkmctl("swap stiff --at-cycle " + std::to_string(plan.back_at) + " --graph " + graph,
                 &status);
    EXPECT_EQ(status, 0) << out;
  }
  for (auto& p : nodes)
    EXPECT_EQ(p.wait(), 0) << read_text(dir + "/supervisor.log")
                           << read_text(dir + "/drive_loop.log");
  SwapRun run;
  run.rows = read_record(dir + "/plant.csv", n, m);
  const auto events = recorded_events(dir + "/run.mcap");
  for (const auto& e : events) EXPECT_EQ(e.stop(), msg::STOP_NONE) << describe(events);
  const auto swap = find_event(events, msg::REASON_SWAP);
  EXPECT_TRUE(swap) << describe(events);
  if (!swap) return run;
  run.at = static_cast<long long>(swap->seq());
  EXPECT_EQ(run.at, kSwapAt) << "the swap's own cycle";
  for (const auto& e : events)
    if (e.reason() == msg::REASON_SWAP && static_cast<long long>(e.seq()) > run.at)
      run.back_at = static_cast<long long>(e.seq());
  if (plan.back_at > 0) {
    EXPECT_EQ(run.back_at, plan.back_at) << describe(events);
  }
  run.stiff = recorded_efforts(dir + "/run.mcap", "stiff", n);
  run.soft = recorded_efforts(dir + "/run.mcap", "soft", n);
  // Each controller said what it was: soft a standby, then running; stiff the reverse.
  EXPECT_TRUE(reported(reported_states(dir + "/run.mcap", "ctrl.soft"), msg::NODE_STANDBY,
                       msg::NODE_RUNNING));
  EXPECT_TRUE(reported(reported_states(dir + "/run.mcap", "ctrl.stiff"), msg::NODE_RUNNING,
                       msg::NODE_STANDBY));
  const auto actives = recorded<msg::ActiveController>(dir + "/run.mcap", "active");
  const std::string last = plan.back_at > 0 ? "stiff" : "soft";
  const auto last_at = static_cast<std::uint64_t>(plan.back_at > 0 ? plan.back_at : kSwapAt);
  EXPECT_TRUE(!actives.empty() && std::string(actives.back().controller_id().c_str()) == last &&
              actives.back().seq() == last_at)
      << actives.size();
  std::printf("[figure] swapped stiff -> soft at cycle %lld of %zu\n", run.at, run.rows.size());
  return run;
}

// The commanded efforts of two runs, cycle by cycle: how many cycles differ, and the first.
struct RunDifference {
  long long cycles = 0, differing = 0, first = -1;
  double worst = 0;
};
RunDifference compare_commands(const std::vector<Row>& a, const std::vector<Row>& b) {
  RunDifference d;
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
    ++d.cycles;
    double w = 0;
    for (std::size_t i = 0; i < a[k].commanded.size(); ++i)
      w = std::max(w, std::abs(a[k].commanded[i] - b[k].commanded[i]));
    if (w > 0 && d.differing++ == 0) d.first = static_cast<long long>(k);
    d.worst = std::max(d.worst, w);
  }
  return d;
}

// With no hand-over (swap_handover_s: 0): from the swap cycle on, the plant is commanded exactly
// the new controller's efforts, before it exactly the old one's; no trip.
TEST(Supervisor, HotSwapForwardsTheShadowControllerFromTheSwapCycleOn) {
  const auto run = run_swap("sup_swap", 20, "supervisor { swap_handover_s: 0 }");
  ASSERT_GT(run.at, 100) << "the swap came too early to show anything";
  ASSERT_LT(run.at + 100, static_cast<long long>(run.rows.size())) << "the swap came too late";
  int checked_before = 0, checked_after = 0, differ = 0;
  for (const auto& r : run.rows) {
    if (r.k == run.at) continue;  // the swap's own cycle: either, depending on what came first
    const auto& source = r.k < run.at ? run.stiff : run.soft;
    const auto it = source.find(static_cast<std::uint64_t>(r.k));
    if (it == source.end()) continue;  // the recorder may miss a sample; the plant does not
    for (std::size_t i = 0; i < it->second.size(); ++i)
      ASSERT_EQ(r.commanded[i], it->second[i]) << "cycle " << r.k << " actuator " << i;
    ++(r.k < run.at ? checked_before : checked_after);
    if (r.k > run.at) {
      const auto other = run.stiff.find(static_cast<std::uint64_t>(r.k));
      if (other != run.stiff.end() && std::abs(other->second[0] - it->second[0]) > 1e-6) ++differ;
    }
  }
  EXPECT_GT(checked_before, 90);
  EXPECT_GT(checked_after, 90);
  EXPECT_GT(differ, 10) << "the two controllers answered alike: the swap shows nothing";
}

// Bumpless (the default hand-over, τ = 0.05 s, as Controller::hand_over does in process): the
// first command from the new controller, at k1, is the one applied before it exactly; from then
// on command(k) − Γ_soft(k) = (command(k1 − 1) − Γ_soft(k1))·exp(−(k − k1)·dt/τ).
//
// Lockstep standbys answer every state (the supervisor waits for them), and the swap is at a
// named cycle: a second run gives the same command at every cycle, to the last bit.
TEST(Supervisor, HotSwapHandsOverBumplesslyAndTheOffsetDecays) {
  constexpr double kTau = 0.05, kDt = 1.0 / 500;
  const auto run = run_swap("sup_swap_handover", 21, "");
  const auto again = run_swap("sup_swap_handover_again", 24, "");
  const auto d = compare_commands(run.rows, again.rows);
  std::printf("[figure] two lockstep runs with a swap: %lld of %lld commands differ (worst %.3g)\n",
              d.differing, d.cycles, d.worst);
  EXPECT_EQ(run.rows.size(), again.rows.size());
  EXPECT_EQ(d.differing, 0) << "first at cycle " << d.first;
  ASSERT_GT(run.at, 100);
  ASSERT_LT(run.at + 200, static_cast<long long>(run.rows.size()));
  const auto& rows = run.rows;
  // k1: the first cycle from the swap on not commanded the old controller's effort.
  long long k1 = -1;
  for (long long k = run.at; k < run.at + 3 && k1 < 0; ++k) {
    const auto s = run.stiff.find(static_cast<std::uint64_t>(k));
    ASSERT_NE(s, run.stiff.end()) << "cycle " << k << " missing from the recording";
    if (rows[k].commanded != s->second) k1 = k;
  }
  ASSERT_GE(k1, run.at) << "the old controller's efforts went on after the swap";
  const auto c = check_hand_over(rows, run.soft, k1, kDt, kTau, 150);
  std::printf(
      "[figure] hand-over at cycle %lld: initial offset up to %.4f N·m, decayed as "
      "exp(-t/%.2f s) over %d checked cycles\n",
      k1, c.initial_offset, kTau, c.checked);
  EXPECT_EQ(c.mismatches, 0) << "hand-over at cycle " << k1 << ": " << c.first;
  EXPECT_GT(c.checked, 100);
}

// k1 of a swap at `at`: the first cycle from it on not commanded `from`'s effort (-1: none).
long long first_cycle_not_of(const SwapRun& run, long long at,
                             const std::map<std::uint64_t, std::vector<double>>& from) {
  for (long long k = at; k < at + 3; ++k) {
    const auto s = from.find(static_cast<std::uint64_t>(k));
    if (s == from.end()) return -1;
    if (run.rows[k].commanded != s->second) return k;
  }
  return -1;
}

// small_delta_swap.pbtxt with its "soft" controller (1) a plugin law, written to `path`: `law` of
// `plugin` with the parameter lines `parameters`.
std::string swap_scenario_with_plugin_soft(const std::string& path, const std::string& law,
                                           const std::string& plugin,
                                           const std::string& parameters) {
  std::string text = read_text(kData + "/small_delta_swap.pbtxt");
  const auto soft = text.find("controller {\n  label: \"CT soft\"");
  EXPECT_NE(soft, std::string::npos);
  text = text.substr(0, soft) + "controller {\n  label: \"" + law + "\"\n  law: \"" + law +
         "\"\n  plugin: \"" + plugin + "\"\n" + parameters + "}\n";
  std::ofstream(path) << text;
  return path;
}

// Issue 30: one's own law from a plugin (examples/controller_plugin's my_pd, built as a project
// outside the tree builds it) as the standby of a running lockstep cell: swapped in mid-motion
// and back, each hand-over bumpless (the first command the one applied, the offset decaying as
// the built-in laws' does), no stop, and a second run equal to the bit.
TEST(Supervisor, APluginLawIsSwappedIntoAMovingCellAndBackBumplessly) {
  constexpr double kTau = 0.05, kDt = 1.0 / 500;
  constexpr long long kBack = 9000;
  const std::string dir = test_dir("sup_swap_plugin_scenario");
  // 1 000 cycles/s: the swap back is asked after the first is seen done, 5 s before its cycle.
  const SwapPlan plan{
      swap_scenario_with_plugin_soft(dir + "/delta_swap_plugin.pbtxt", "my_pd", my_pd_plugin(),
                                     "  parameter { name: \"kp\" value: 400 }\n"
                                     "  parameter { name: \"kd\" value: 3 }\n"),
      kBack, "plant { lockstep_max_rate_hz: 1000 }"};
  std::printf("[figure] the plugin: %s\n", my_pd_plugin().c_str());
  const auto run = run_swap("sup_swap_plugin", 27, "", {}, plan);
  const auto again = run_swap("sup_swap_plugin_again", 28, "", {}, plan);
  const auto d = compare_commands(run.rows, again.rows);
  std::printf(
      "[figure] two lockstep runs swapping to the plugin law and back: %lld of %lld "
      "commands differ\n",
      d.differing, d.cycles);
  EXPECT_EQ(d.differing, 0) << "first at cycle " << d.first;
  ASSERT_EQ(run.back_at, kBack);
  const long long k_in = first_cycle_not_of(run, run.at, run.stiff);
  const long long k_back = first_cycle_not_of(run, run.back_at, run.soft);
  ASSERT_GE(k_in, run.at) << "the built-in law's efforts went on after the swap";
  ASSERT_GE(k_back, run.back_at) << "the plugin law's efforts went on after the swap back";
  const auto in_check = check_hand_over(run.rows, run.soft, k_in, kDt, kTau, 150);
  const auto back_check = check_hand_over(run.rows, run.stiff, k_back, kDt, kTau, 150);
  std::printf(
      "[figure] plugin law in at cycle %lld (offset up to %.4f N·m), back at %lld (%.4f "
      "N·m), both decayed as exp(-t/%.2f s)\n",
      k_in, in_check.initial_offset, k_back, back_check.initial_offset, kTau);
  EXPECT_EQ(in_check.mismatches, 0) << in_check.first;
  EXPECT_EQ(back_check.mismatches, 0) << back_check.first;
}

// Issue 30: a law on trial that goes wrong after its swap into a moving cell — the test plugin's
// PD, from a chosen cycle on, stuck in its compute (hang_after_s) or answering NaN (nan_after_s)
// — hands the robot back to the built-in law it replaced, listed as the failover
// (`failover: ["stiff"]`, stiff active at the start): at that very cycle (lockstep), no stop, the
// run complete, the take-over the swap's bumpless hand-over. A stuck law's process is the only
// one that does not end by itself.
void expect_a_plugin_fault_fails_over(const std::string& name, int slot,
                                      const std::string& fault_parameter) {
  constexpr double kTau = 0.05, kDt = 1.0 / 500;
  constexpr long long kFaultAt = kSwapAt + 1000;  // 2 s on the plugin law
  const bool stuck = fault_parameter == "hang_after_s";
  const std::string dir = test_dir(name);
  const std::string scenario = swap_scenario_with_plugin_soft(
      dir + "/delta_plugin_fault.pbtxt", "test_pd", PKM_TEST_LAWS,
      "  parameter { name: \"kp\" value: 400 }\n  parameter { name: \"kd\" value: 3 }\n"
      "  parameter { name: \"" +
          fault_parameter + "\" value: " + std::to_string((kFaultAt - 0.5) * kDt) + " }\n");
  const std::string graph =
      write_graph(dir, scenario, private_domain(slot), name + "/",
                  kStiffAndSoft +
                      "plant { lockstep_max_rate_hz: 2500 hold_cycles: 50 }\n"
                      "supervisor { failover: [\"stiff\"] effort_deadline_cycles: 20 }\n");
  std::vector<Process> cell;
  start_stiff_and_soft(cell, graph, dir);  // supervisor, trajectory, stiff, soft, logger, plant
  std::string said;
  ASSERT_TRUE(supervisor_running(graph, 30, &said)) << said;
  int status = -1;
  const std::string out =
      pkmctl("swap soft --at-cycle " + std::to_string(kSwapAt) + " --graph " + graph, &status);
  EXPECT_EQ(status, 0) << out;
  for (std::size_t i = 0; i < cell.size(); ++i) {
    if (i == 3 && stuck) continue;  // still in its law's compute
    EXPECT_EQ(cell[i].wait(), 0) << read_text(dir + "/supervisor.log");
  }
  if (stuck) {
    cell[3].signal(SIGKILL);
    EXPECT_EQ(cell[3].wait(), 128 + SIGKILL) << "the stuck plugin law's process ended by itself";
  }
  const auto robot = pkm::robots::make_robot("delta");
  const auto rows = read_record(dir + "/plant.csv", robot.num_actuators(), robot.num_dof());
  const auto events = recorded_events(dir + "/run.mcap");
  for (const auto& e : events) EXPECT_EQ(e.stop(), msg::STOP_NONE) << describe(events);
  const auto swap = find_event(events, msg::REASON_SWAP);
  ASSERT_TRUE(swap) << describe(events);
  EXPECT_EQ(static_cast<long long>(swap->seq()), kSwapAt);
  const auto failover = find_event(events, msg::REASON_FAILOVER);
  ASSERT_TRUE(failover) << describe(events);
  const auto at = static_cast<long long>(failover->seq());
  EXPECT_EQ(at, kFaultAt) << "lockstep: the state the plugin law failed";
  EXPECT_NE(std::string(failover->text()).find("controller 'soft' lost"), std::string::npos)
      << failover->text();
  EXPECT_NE(std::string(failover->text()).find("failover to 'stiff'"), std::string::npos);
  const auto results = recorded<msg::RunResult>(dir + "/run.mcap", "result");
  ASSERT_EQ(results.size(), 1u);
  EXPECT_FALSE(results[0].fault());
  EXPECT_EQ(static_cast<long long>(rows.size()), results[0].samples()) << "the run complete";
  EXPECT_GT(results[0].samples(), kFaultAt + 1000);
  for (const auto& r : rows)
    for (double c : r.commanded) ASSERT_TRUE(std::isfinite(c)) << "cycle " << r.k;
  const auto check =
      check_hand_over(rows, recorded_efforts(dir + "/run.mcap", "stiff", robot.num_actuators()), at,
                      kDt, kTau, 150);
  std::printf(
      "[figure] plugin law in at cycle %lld, %s from %lld, failover to the built-in law at %lld "
      "(%s; offset up to %.4f N·m, decayed as exp(-t/%.2f s)), RMSE_T %.4f mm, no stop\n",
      kSwapAt, stuck ? "stuck" : "NaN", kFaultAt, at, failover->text().c_str(),
      check.initial_offset, kTau, results[0].rmse_translation_mm());
  EXPECT_EQ(check.mismatches, 0) << check.first;
}

TEST(Supervisor, APluginLawStuckAfterItsSwapFailsOverToTheBuiltInLawItReplaced) {
  expect_a_plugin_fault_fails_over("sup_plugin_hang", 34, "hang_after_s");
}

TEST(Supervisor, APluginLawsNanAfterItsSwapFailsOverToTheBuiltInLawItReplaced) {
  expect_a_plugin_fault_fails_over("sup_plugin_nan_failover", 35, "nan_after_s");
}

// Issue 27: a hot swap between a controller composed with the plant and the supervisor (one
// process, drive_loop) and one in a process of its own, both ways: bumpless as between two
// separate ones, to the bit of the separate run (lockstep: the same command at every cycle).
TEST(Supervisor, AHotSwapBetweenAComposedAndASeparateControllerWorksBothWays) {
  const auto separate = run_swap("sup_swap_separate", 29, "");
  const auto from_composed = run_swap("sup_swap_from_composed", 30, "", "ctrl.stiff");
  const auto to_composed = run_swap("sup_swap_to_composed", 31, "", "ctrl.soft");
  for (const auto* run : {&from_composed, &to_composed}) {
    const auto d = compare_commands(separate.rows, run->rows);
    std::printf("[figure] swap %s: %lld of %lld commands differ from the separate layout's\n",
                run == &from_composed ? "composed -> separate" : "separate -> composed",
                d.differing, d.cycles);
    EXPECT_EQ(run->at, separate.at);
    EXPECT_EQ(run->rows.size(), separate.rows.size());
    EXPECT_EQ(d.differing, 0) << "first at cycle " << d.first;
  }
}

// Issue 13 through the real processes (lockstep): two controllers of the same law, "a" active
// and "b" its hot standby (`supervisor { failover: ["b"] }`), each perhaps with a fault of its
// own (`inject`); with `signal_a_after_ms` ≥ 0, `signal` (kill -9, or SIGSTOP and SIGCONT 3 s
// later: longer than lockstep takes to call a silent controller lost, 2 s) to "a" that long after
// the run started.
struct FailoverRun {
  std::string dir, scenario;
  std::vector<Row> rows;
  std::vector<msg::Event> events;
  std::vector<msg::RunResult> results;
  std::int64_t signal_ns = 0;  // when "a" was signalled (CLOCK_MONOTONIC, as Event.stamp_ns)
};

// `compose_a`: "a" runs in one process with the plant and the supervisor (drive_loop).
FailoverRun run_failover(const std::string& name, int slot, const std::string& a_inject,
                         const std::string& b_inject, int signal_a_after_ms = -1,
                         int signal = SIGKILL, bool compose_a = false) {
  FailoverRun run;
  run.dir = test_dir(name);
  run.scenario = kData + "/small_delta_swap.pbtxt";
  const auto robot = pkm::robots::make_robot("delta");
  const int n = robot.num_actuators(), m = robot.num_dof();
  auto controller = [](const char* id, const std::string& inject) {
    return "node { name: \"ctrl." + std::string(id) + "\" kind: CONTROLLER controller: 0 " +
           "controller_id: \"" + id + "\"" +
           (inject.empty() ? std::string() : " inject { " + inject + " }") + " }\n";
  };
  const std::string graph =
      write_graph(run.dir, run.scenario, private_domain(slot), name + "/",
                  "node { name: \"trajectory\" kind: TRAJECTORY }\n" + controller("a", a_inject) +
                      controller("b", b_inject) +
                      "node { name: \"supervisor\" kind: SUPERVISOR }\n"
                      "node { name: \"logger\" kind: LOGGER }\n"
                      "node { name: \"plant_server\" kind: PLANT_SERVER }\n"
                      "active_controller: \"a\"\n"
                      "supervisor { failover: [\"b\"] effort_deadline_cycles: 20 }\n"
                      "plant { lockstep_max_rate_hz: 2500 hold_cycles: 50 }\n" +
                      (compose_a ? "process { name: \"drive_loop\" node: [\"plant_server\", "
                                   "\"supervisor\", \"ctrl.a\"] }\n"
                                 : ""));
  auto node = [&](const std::string& node_name, const std::string& program,
                  const std::string& extra) {
    return node_process(graph, run.dir, node_name, program, extra);
  };
  std::vector<Process> nodes;
  nodes.push_back(node("trajectory", "trajectory", ""));
  nodes.push_back(node("logger", "logger", " --record " + run.dir + "/run.mcap"));
  if (!compose_a) {
    nodes.push_back(node("supervisor", "supervisor", ""));
    nodes.push_back(node("plant_server", "plant_server", " --record " + run.dir + "/plant.csv"));
  }
  Process a = compose_a ? drive_loop_process(graph, run.dir) : node("ctrl.a", "controller", "");
  Process b = node("ctrl.b", "controller", "");
  if (signal_a_after_ms >= 0) {
    (void)supervisor_running(graph, 20);  // mid-run is measured from here
    std::this_thread::sleep_for(std::chrono::milliseconds(signal_a_after_ms));
    a.signal(signal);
    run.signal_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                        std::chrono::steady_clock::now().time_since_epoch())
                        .count();
    if (signal == SIGSTOP) {
      std::this_thread::sleep_for(std::chrono::milliseconds(3000));
      a.signal(SIGCONT);
    }
  }
  // Killed from outside or by its own injected crash: SIGKILL either way; a frozen and continued
  // one finishes the run as a standby.
  const bool killed = !a_inject.empty() || (signal_a_after_ms >= 0 && signal == SIGKILL);
  // Composed, "a" throws and stops alone: its process runs the loop to the end, and says so.
  EXPECT_EQ(a.wait(), compose_a ? 1
                      : killed  ? 128 + SIGKILL
                                : 0)
      << read_text(run.dir + "/drive_loop.log");
  EXPECT_EQ(b.wait(), b_inject.empty() ? 0 : 128 + SIGKILL);
  for (auto& p : nodes) EXPECT_EQ(p.wait(), 0) << read_text(run.dir + "/supervisor.log");
  run.rows = read_record(run.dir + "/plant.csv", n, m);
  run.events = recorded_events(run.dir + "/run.mcap");
  run.results = recorded<msg::RunResult>(run.dir + "/run.mcap", "result");
  return run;
}

// The take-over at `at`: no stop, the run complete and tracking (RMSE_T within 1.5× of the
// fault-free run in process), and what the take-over adds to a cycle's step between commands no
// more than the fault-free run's largest step.
void expect_bumpless_take_over(const FailoverRun& run, long long at) {
  const int n = 3;
  const auto& rows = run.rows;
  for (const auto& e : run.events) EXPECT_EQ(e.stop(), msg::STOP_NONE) << describe(run.events);
  const auto reference_scenario = pkm::scenarios::Scenario::load(run.scenario);
  const auto reference = reference_scenario.run(run.dir + "/in_process");
  ASSERT_EQ(static_cast<int>(rows.size()), reference.controllers[0].run.samples);
  ASSERT_EQ(run.results.size(), 1u);
  EXPECT_FALSE(run.results[0].fault());
  const double ratio =
      run.results[0].rmse_translation_mm() / reference.controllers[0].run.rmse_translation_mm;
  EXPECT_LE(ratio, 1.5);
  double bump = 0;
  for (long long k = std::max(1LL, at - 5); k < std::min<long long>(at + 50, rows.size()); ++k)
    for (int i = 0; i < n; ++i)
      bump = std::max(bump, std::abs(rows[k].commanded[i] - rows[k - 1].commanded[i]));
  const auto ff = in_process_efforts(run.dir + "/in_process/" + reference_scenario.spec().name() +
                                         "_" + reference.controllers[0].label + ".csv",
                                     n);
  const double fault_free = largest_step(ff);
  ASSERT_GT(fault_free, 0);
  const double added = added_step(rows, ff, at - 5, at + 50);
  std::printf(
      "[figure] failover a -> b at cycle %lld: RMSE_T %.4f mm (fault-free %.4f, %.2f×), largest "
      "step around the take-over %.4f N·m (fault-free run's largest %.4f)\n",
      at, run.results[0].rmse_translation_mm(), reference.controllers[0].run.rmse_translation_mm,
      ratio, bump, fault_free);
  EXPECT_LE(added, fault_free) << "the take-over adds more than a fault-free step";
  std::printf("[figure] the take-over adds at most %.4f N·m to a cycle's step\n", added);
}

// Issue 26, DDS Security: an id answers for its own identity. A secure lockstep cell with two
// controllers ("stiff" active, "soft" its standby) and a swap to soft at cycle 6000, run twice:
// undisturbed, and with a process holding soft's identity — its certificate and key, stolen; its
// permissions let it write efforts — that answers every state under "stiff" from before the start
// (tests/intruder.cc --answer-states 0). The supervisor knows each id's identity from its node's
// certificate (the GUID prefix carries the subject's hash, both vendors): every one of the
// intruder's efforts is refused as foreign_identity — not even a conflict at the start gate —,
// soft's own efforts still shadow, the swap to soft is carried out, and the drives apply exactly
// what they applied undisturbed.
struct IdentityRun {
  std::vector<Row> rows;
  long long identity = 0, conflict = 0, swaps = 0, shadows = -1;
  bool fault = true;
  std::string intruder;
};

IdentityRun run_identity_cell(const std::string& name, int slot, bool intruded) {
  const std::string dir = test_dir(name);
  const std::string graph =
      write_graph(dir, kData + "/small_delta_swap.pbtxt", private_domain(slot), name + "/",
                  kStiffAndSoft + "plant { lockstep_max_rate_hz: 1000 }\n", "security: \"pki\"");
  std::filesystem::remove_all(dir + "/pki");
  std::filesystem::remove(dir + "/done");
  int status = -1;
  const std::string init = pkmctl("security init " + graph + " --out " + dir + "/pki", &status);
  EXPECT_EQ(status, 0) << init;
  std::vector<Process> cell;
  if (intruded)
    cell.emplace_back(std::string(PKM_INTRUDER) + " --graph " + graph + " --until " + dir +
                          "/done --answer-states 0 --controller stiff --pki " + dir +
                          "/pki --as ctrl.soft",
                      dir + "/intruder.log");
  start_stiff_and_soft(cell, graph, dir);
  IdentityRun r;
  EXPECT_TRUE(supervisor_running(graph, 30)) << read_text(dir + "/supervisor.log");
  const std::string swap = pkmctl("swap soft --at-cycle 6000 --graph " + graph, &status);
  EXPECT_EQ(status, 0) << swap;
  for (std::size_t i = intruded ? 1 : 0; i < cell.size(); ++i)
    EXPECT_EQ(cell[i].wait(), 0) << read_text(dir + "/supervisor.log");
  std::ofstream(dir + "/done") << "";
  if (intruded) (void)cell[0].wait(), r.intruder = read_text(dir + "/intruder.log.out");
  for (const auto& x : recorded<msg::Rejection>(dir + "/run.mcap", "rejections")) {
    r.identity += std::string(x.check().c_str()) == "foreign_identity";
    r.conflict += std::string(x.check().c_str()) == "writer_conflict";
  }
  for (const auto& e : recorded_events(dir + "/run.mcap"))
    r.swaps += e.reason() == msg::REASON_SWAP;
  const auto results = recorded<msg::RunResult>(dir + "/run.mcap", "result");
  r.fault = results.size() != 1 || results[0].fault();
  const std::string log = read_text(dir + "/supervisor.log");
  if (const auto at = log.find("shadow efforts "); at != std::string::npos)
    r.shadows = std::atoll(log.c_str() + at + 15);
  r.rows = read_record(dir + "/plant.csv", 3, 3);
  return r;
}

TEST(Supervisor, InASecureCellAnotherControllersKeyCannotWriteUnderTheActiveId) {
  const IdentityRun plain = run_identity_cell("sup_identity_undisturbed", 43, false);
  const IdentityRun intruded = run_identity_cell("sup_identity_intruded", 44, true);
  std::printf("[figure] intruder with soft's key: %s", intruded.intruder.c_str());
  std::printf(
      "[figure] refused %lld as foreign_identity, %lld writer_conflict; soft shadowed %lld "
      "efforts, %lld swap(s); undisturbed: %lld shadowed, %lld swap(s)\n",
      intruded.identity, intruded.conflict, intruded.shadows, intruded.swaps, plain.shadows,
      plain.swaps);
  EXPECT_GT(intruded.identity, 1000);
  EXPECT_EQ(intruded.conflict, 0);
  EXPECT_FALSE(plain.fault);
  EXPECT_FALSE(intruded.fault);
  EXPECT_EQ(plain.swaps, 1);
  EXPECT_EQ(intruded.swaps, 1);
  EXPECT_GT(intruded.shadows, 1000) << "soft's own efforts shadow";
  ASSERT_EQ(plain.rows.size(), intruded.rows.size());
  ASSERT_FALSE(plain.rows.empty());
  long long differ = 0;
  for (std::size_t k = 0; k < plain.rows.size(); ++k)
    differ += plain.rows[k].applied != intruded.rows[k].applied;
  EXPECT_EQ(differ, 0) << "cycles whose applied efforts differ from the undisturbed run's";
}

// Issue 14: in a secure cell only the operator's identity moves the cell. A lockstep run with two
// controllers and DDS Security (`pkmctl security init`): while it runs, `pkmctl stop`, `reset`
// and `swap` without the operator's files — a participant without DDS Security (the cell's
// domain and prefix, no graph), or the graph with the operator's key missing — are refused with
// a clear message and the cell hears nothing; with them, `swap soft`, `stop --category 2` and
// `reset` are carried out. On record: one swap and one stop, both pkmctl's as the operator.
TEST(Supervisor, InASecureCellOnlyTheOperatorIdentityStopsResetsAndSwaps) {
  namespace fs = std::filesystem;
  const std::string name = "sup_secure_operator";
  const std::string dir = test_dir(name);
  const int domain = private_domain(41);
  const std::string prefix = graph_topic_prefix(name + "/");
  const std::string nodes =
      kStiffAndSoft +
      // 10 201 cycles: ≥ 17 s, for an operator whose every pkmctl takes ≈ 2 s (its handshakes)
      "plant { lockstep_max_rate_hz: 600 }\n";
  const std::string graph = write_graph(dir, kData + "/small_delta_swap.pbtxt", domain, name + "/",
                                        nodes, "security: \"pki\"");
  fs::remove_all(dir + "/pki");
  int status = -1;
  std::string out = pkmctl("security init " + graph + " --out " + dir + "/pki", &status);
  ASSERT_EQ(status, 0) << out;
  // The same graph on a machine without the operator's key.
  fs::remove_all(dir + "/no_operator");
  fs::copy(dir + "/pki", dir + "/no_operator", fs::copy_options::recursive);
  fs::remove(dir + "/no_operator/operator/key.pem");
  const std::string keyless = dir + "/keyless.pbtxt";
  {
    std::string text = read_text(graph);
    text.replace(text.find("security: \"pki\""), 15, "security: \"no_operator\"");
    std::ofstream(keyless) << text;
  }
  std::vector<Process> cell;
  start_stiff_and_soft(cell, graph, dir);
  ASSERT_TRUE(supervisor_running(graph, 30)) << read_text(dir + "/supervisor.log");
  // Without the operator's files, at once (each waits 3 s for a cell that never answers it).
  const std::string plain = " --domain " + std::to_string(domain) + " --prefix " + prefix;
  const std::vector<std::string> refused = {"stop" + plain, "reset" + plain, "swap soft" + plain,
                                            "stop --graph " + keyless};
  std::vector<std::string> said(refused.size());
  std::vector<int> statuses(refused.size(), -1);
  {
    std::vector<std::thread> threads;
    for (std::size_t i = 0; i < refused.size(); ++i)
      threads.emplace_back([&, i] { said[i] = pkmctl(refused[i], &statuses[i]); });
    for (auto& t : threads) t.join();
  }
  for (std::size_t i = 0; i < refused.size(); ++i) {
    std::printf("[figure] pkmctl %s: exit %d: %s", refused[i].c_str(), statuses[i],
                said[i].c_str());
    EXPECT_NE(statuses[i], 0) << refused[i] << ": " << said[i];
  }
  for (int i = 0; i < 3; ++i)
    EXPECT_NE(said[i].find("no cell answers on domain " + std::to_string(domain)),
              std::string::npos)
        << said[i];
  EXPECT_NE(
      said[3].find("DDS Security: " +
                   (fs::path(dir) / "no_operator/operator/key.pem").lexically_normal().string() +
                   ": no such file"),
      std::string::npos)
      << said[3];
  std::string said_status;
  EXPECT_TRUE(supervisor_running(graph, 1, &said_status))
      << "a refused request reached the supervisor, or status did not see it: " << said_status;
  // The operator.
  out = pkmctl("swap soft --graph " + graph, &status);
  EXPECT_EQ(status, 0) << out;
  out = pkmctl("stop --category 2 --graph " + graph, &status);
  EXPECT_EQ(status, 0) << out;
  bool holding = false;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!holding && std::chrono::steady_clock::now() < until) {
    holding = pkmctl("status --json --graph " + graph)
                  .find("\"node\": \"supervisor\", \"state\": \"holding\"") != std::string::npos;
    if (!holding) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_TRUE(holding) << read_text(dir + "/supervisor.log");
  out = pkmctl("reset --graph " + graph, &status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_NE(out.find("resuming at cycle"), std::string::npos) << out;
  for (auto& p : cell) EXPECT_EQ(p.wait(), 0) << read_text(dir + "/supervisor.log");
  const auto events = recorded_events(dir + "/run.mcap");
  int swaps = 0, stops = 0;
  for (const auto& e : events) {
    swaps += e.reason() == msg::REASON_SWAP;
    if (e.reason() == msg::REASON_OPERATOR_STOP) {
      ++stops;
      EXPECT_NE(std::string(e.text().c_str()).find("(pkmctl-"), std::string::npos) << e.text();
    }
  }
  EXPECT_EQ(swaps, 1) << describe(events);
  EXPECT_EQ(stops, 1) << describe(events);
  // Every request the cell heard is the operator's (pkmctl names itself "pkmctl-<pid>").
  const auto requests = recorded<msg::Request>(dir + "/run.mcap", "request");
  std::set<int> verbs;
  for (const auto& r : requests) {
    EXPECT_EQ(std::string(r.client().c_str()).rfind("pkmctl-", 0), 0u) << r.client();
    verbs.insert(static_cast<int>(r.verb()));
  }
  std::printf("[figure] %zu requests on record, all the operator's\n", requests.size());
  // The operator's swap, stop and reset are on record (pkmctl waits for every node to have
  // matched it: before, the logger of a secure cell often had not, and missed them).
  EXPECT_EQ(verbs, (std::set<int>{msg::VERB_SWAP, msg::VERB_STOP, msg::VERB_RESET}));
}

// kill -9 of "a" mid-motion: the plant waits for the command "a" never sends; once "a"'s
// liveliness is lost and it has been silent for the watchdog's periods, "b" takes over — the
// state "a" did not answer is b's — with a REASON_FAILOVER event naming both and no stop.
TEST(Supervisor, AKilledActiveControllerFailsOverToTheStandbyWithoutAStop) {
  const auto run = run_failover("sup_failover", 22, "", "", 1500);
  const auto failover = find_event(run.events, msg::REASON_FAILOVER);
  ASSERT_TRUE(failover) << describe(run.events);
  std::printf("[figure] lockstep: the take-over %.2f s after kill -9 (wall time)\n",
              static_cast<double>(failover->stamp_ns() - run.signal_ns) * 1e-9);
  EXPECT_NE(std::string(failover->text()).find("controller 'a' lost"), std::string::npos);
  EXPECT_NE(std::string(failover->text()).find("failover to 'b'"), std::string::npos);
  const auto at = static_cast<long long>(failover->seq());
  // The take-over state is the first "a" did not answer (lockstep: the plant waited for it). The
  // logger's copy of a's efforts may lack its very last one (a killed writer's sample in flight
  // reaches the supervisor but not the recorder, or the reverse): within one state of it.
  const auto a = recorded_efforts(run.dir + "/run.mcap", "a", 3);
  ASSERT_FALSE(a.empty());
  EXPECT_LE(std::abs(at - (static_cast<long long>(a.rbegin()->first) + 1)), 1);
  expect_bumpless_take_over(run, at);
  // "b" said it was a standby, then running; the cell was told (topic `active`).
  EXPECT_TRUE(reported(reported_states(run.dir + "/run.mcap", "ctrl.b"), msg::NODE_STANDBY,
                       msg::NODE_RUNNING));
  const auto actives = recorded<msg::ActiveController>(run.dir + "/run.mcap", "active");
  ASSERT_FALSE(actives.empty());
  EXPECT_EQ(std::string(actives.back().controller_id().c_str()), "b");
  EXPECT_EQ(actives.back().reason(), msg::REASON_FAILOVER);
  EXPECT_EQ(actives.back().seq(), static_cast<std::uint64_t>(at));
}

// SIGSTOP of "a" mid-motion: the same take-over (its DDS threads are frozen too: liveliness
// lost); SIGCONT 3 s later does not take the machine back — "a" answers again, as a standby,
// to the end of the run, and the supervisor stays on "b".
TEST(Supervisor, AFrozenActiveControllerFailsOverAndDoesNotTakeTheMachineBack) {
  const auto run = run_failover("sup_failover_frozen", 28, "", "", 1000, SIGSTOP);
  const auto failover = find_event(run.events, msg::REASON_FAILOVER);
  ASSERT_TRUE(failover) << describe(run.events);
  std::printf("[figure] lockstep: the take-over %.2f s after SIGSTOP (wall time)\n",
              static_cast<double>(failover->stamp_ns() - run.signal_ns) * 1e-9);
  const auto at = static_cast<long long>(failover->seq());
  expect_bumpless_take_over(run, at);
  const auto actives = recorded<msg::ActiveController>(run.dir + "/run.mcap", "active");
  ASSERT_FALSE(actives.empty());
  EXPECT_EQ(std::string(actives.back().controller_id().c_str()), "b");
  EXPECT_EQ(actives.back().seq(), static_cast<std::uint64_t>(at));
  // Continued, "a" answered the states again after the take-over, and said it was a standby.
  const auto a = recorded_efforts(run.dir + "/run.mcap", "a", 3);
  ASSERT_FALSE(a.empty());
  // (frozen before the take-over, its answers to later states came after SIGCONT)
  EXPECT_GT(static_cast<long long>(a.rbegin()->first), at + 100) << "a answers again";
  EXPECT_TRUE(reported(reported_states(run.dir + "/run.mcap", "ctrl.a"), msg::NODE_RUNNING,
                       msg::NODE_STANDBY));
  // The supervisor stayed on "b" to the end (its last status), though "a" answered again.
  const std::string detail = last_status_detail(run.dir + "/run.mcap", "supervisor");
  EXPECT_NE(detail.find("active=b"), std::string::npos) << detail;
  std::printf(
      "[figure] frozen a: failover at %lld; after SIGCONT a answered up to %llu; final: %s\n", at,
      static_cast<unsigned long long>(a.rbegin()->first), detail.c_str());
}

// A crash at a known cycle (inject CRASH: the process kills itself on that state, unanswered):
// "b" takes over at exactly that state, and a second run gives the same command at every cycle
// — the standby answered every state of both runs (lockstep waits for it).
TEST(Supervisor, ACrashAtAKnownCycleFailsOverTheSameWayInEveryRun) {
  constexpr long long kCrash = 3000;
  const std::string crash = "kind: CRASH at_cycle: " + std::to_string(kCrash);
  const auto run = run_failover("sup_failover_crash", 25, crash, "");
  const auto again = run_failover("sup_failover_crash_again", 26, crash, "");
  for (const auto* r : {&run, &again}) {
    const auto failover = find_event(r->events, msg::REASON_FAILOVER);
    ASSERT_TRUE(failover) << describe(r->events);
    EXPECT_EQ(static_cast<long long>(failover->seq()), kCrash);
  }
  expect_bumpless_take_over(run, kCrash);
  const auto d = compare_commands(run.rows, again.rows);
  std::printf(
      "[figure] two lockstep runs with a failover: %lld of %lld commands differ (worst %.3g)\n",
      d.differing, d.cycles, d.worst);
  EXPECT_EQ(run.rows.size(), again.rows.size());
  EXPECT_EQ(d.differing, 0) << "first at cycle " << d.first;
}

// Issue 27: the active controller composed with the plant and the supervisor (drive_loop), its
// standby in a process of its own: the composed one's cycle throws (inject THROW) at a known
// cycle, it stops alone, and the standby takes over at exactly that state, bumpless, the loop
// never leaving its process.
TEST(Supervisor, AComposedActiveControllerFailsOverToASeparateStandby) {
  constexpr long long kThrow = 3000;
  const auto run =
      run_failover("sup_failover_composed", 32, "kind: THROW at_cycle: " + std::to_string(kThrow),
                   "", -1, SIGKILL, /*compose_a=*/true);
  const auto failover = find_event(run.events, msg::REASON_FAILOVER);
  ASSERT_TRUE(failover) << describe(run.events) << read_text(run.dir + "/drive_loop.log");
  EXPECT_EQ(static_cast<long long>(failover->seq()), kThrow);
  expect_bumpless_take_over(run, kThrow);
  EXPECT_NE(
      read_text(run.dir + "/drive_loop.log").find("the component failed: fault injected (THROW)"),
      std::string::npos);
}

// The standby dies first (it falls out of step: an event, not waited for), then the active one:
// no healthy standby, so the configured stop for a lost controller (category 1), as without
// failover; latched to the end of the run, every command within the limits.
TEST(Supervisor, WithTheStandbyDeadTooALostControllerIsTheConfiguredStop) {
  const auto run = run_failover("sup_failover_none", 27, "kind: CRASH at_cycle: 3000",
                                "kind: CRASH at_cycle: 2000");
  EXPECT_FALSE(find_event(run.events, msg::REASON_FAILOVER)) << describe(run.events);
  const auto out_of_step = find_event_text(run.events, "standby 'b' did not answer state 2000");
  EXPECT_TRUE(out_of_step) << describe(run.events);
  const auto lost = find_event_text(run.events, "controller 'a' lost");
  ASSERT_TRUE(lost) << describe(run.events);
  EXPECT_EQ(lost->stop(), msg::STOP_CAT1);
  EXPECT_EQ(lost->seq(), 3000u);
  const auto supervisor = reported_states(run.dir + "/run.mcap", "supervisor");
  ASSERT_FALSE(supervisor.empty());
  EXPECT_EQ(supervisor.back(), msg::NODE_FAULT) << "the stop latches to the end";
  const auto off = first_torque_off(run.rows, 3000);
  ASSERT_LT(off, run.rows.size()) << "no torque off after the stop";
  for (std::size_t k = off; k < run.rows.size(); ++k)
    ASSERT_NE(run.rows[k].mode, static_cast<int>(msg::MODE_RUN)) << "cycle " << k;
  expect_within(run.rows, pkm::robots::make_robot("delta").effort_limits());
}

}  // namespace
