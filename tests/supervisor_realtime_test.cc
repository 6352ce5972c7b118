// The supervisor's and the plant's watchdogs in realtime mode, through the real processes: a
// controller killed (-9) or frozen (SIGSTOP) mid-run leads the supervisor (DDS DEADLINE /
// LIVELINESS on its efforts) into the configured controlled stop; a killed supervisor makes the
// plant's drives remove torque within hold_cycles. Run serially (CTest RUN_SERIAL): the
// deadlines are real time.
#include <climits>
#include <fstream>

#include "launch_json.h"
#include "netns_hosts.h"
#include "pkm/scenarios/scenario.h"
#include "run_timeline.h"
#include "supervisor_harness.h"

namespace {

using namespace pkm::cell::testing;

// On this 2-core CI host natural streaks of up to ~40 missed cycles occur (5 processes, their DDS
// threads and whatever else runs): the watchdogs are set above them, the supervisor's below the
// plant's (which is below the liveliness lease, 200 cycles) so that a lost controller gets the
// controlled stop, not the drives' torque off.
constexpr int kDeadlineCycles = 75, kHoldCycles = 150;
// The loop's nodes on one CPU, as the main job runs them: a stalled vCPU then stalls the whole
// loop, plant included (its clock slips), instead of one node while the others run on.
constexpr int kLoopCpu = 1;
const std::string kRealtime =
    "mode: REALTIME supervisor { effort_deadline_cycles: " + std::to_string(kDeadlineCycles) +
    " workspace { box_min: [-0.5, -0.5, -0.8] box_max: [0.5, 0.5, -0.1] } } plant { hold_cycles: " +
    std::to_string(kHoldCycles) + " }";

// The drives hold a command at most 50 cycles (0.1 s; longer, the moving Delta drifts out of
// reach on a held effort); the supervisor's watchdog below theirs, as the graph loader requires.
constexpr int kDriveHold = 50;
const std::string kRealtimeShortHold =
    "mode: REALTIME supervisor { effort_deadline_cycles: 45 workspace { box_min: [-0.5, -0.5, "
    "-0.8] box_max: [0.5, 0.5, -0.1] } } plant { hold_cycles: " +
    std::to_string(kDriveHold) + " }";

// The controller is signalled 2 s into the run: the supervisor's controlled stop follows within
// effort_deadline_cycles of its last answer. Disturbed (counted, not run again) when the recording
// shows the stop came before the signal — a watchdog that fired on a host stall (this VM stalls
// whole vCPUs for up to ~100 ms: bench/periodic_loop_bench); what is still checked then is that
// the stop held every limit and latched to the end.
void controller_loss_stops_the_robot(int signal, int slot) {
  Cell cell("sup_rt_" + std::to_string(signal), kData + "/small_delta_rt.pbtxt", kRealtime, "",
            slot, kLoopCpu);
  if (!start_running(cell)) return;  // failed (reported)
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  const auto signalled_at = steady_now_ns();
  cell.controller->signal(signal);
  cell.finish(30);
  const auto rows = cell.rows();
  const auto events = cell.events();
  const long long fault = RunTimeline(cell.dir + "/run.mcap").seq_at(signalled_at);
  expect_within(rows, limits_of(cell));
  const auto lost = find_event_text(events, "' lost:");  // "controller 'c0' lost: …"
  const auto early = stop_before(events, fault);
  if (early) {
    note_run(true, "stopped at cycle " + std::to_string(early->seq()) + " (" +
                       early->text().c_str() + "), before the signal at cycle " +
                       std::to_string(fault));
    ASSERT_FALSE(rows.empty());
    for (double x : rows.back().applied) EXPECT_EQ(x, 0.0) << "the early stop did not latch";
    return;
  }
  EXPECT_TRUE(lost) << describe(events) << cell.logs();
  if (!lost) return;
  note_run(false, "signal at cycle " + std::to_string(fault) + ", lost at cycle " +
                      std::to_string(lost->seq()));
  // The controller's last answer: the plant's last fresh command before the reaction (the
  // recording may miss a few efforts: a recorder is not in the loop).
  long long last = -1;
  for (const auto& r : rows)
    if (r.fresh && r.mode == 0 && r.k < static_cast<long long>(lost->seq())) last = r.k;
  EXPECT_GT(last, 500) << describe(events);
  EXPECT_STREQ(lost->node().c_str(), "supervisor");
  EXPECT_EQ(lost->stop(), msg::STOP_CAT1);
  std::printf("[figure] controller %s after cycle %lld: supervisor reacted at cycle %llu\n",
              signal == SIGKILL ? "killed" : "frozen", last,
              static_cast<unsigned long long>(lost->seq()));
  // The watchdog counts the plant's cycles: exactly effort_deadline_cycles unanswered states.
  EXPECT_GE(static_cast<long long>(lost->seq()), last);
  EXPECT_LE(static_cast<long long>(lost->seq()), last + kDeadlineCycles + 10);
  // A controlled stop from the supervisor, then torque off; the plant kept getting commands.
  const std::size_t off = first_torque_off(rows, static_cast<std::size_t>(lost->seq()));
  EXPECT_LT(off, rows.size()) << describe(events) << cell.logs();
  EXPECT_LT(off, lost->seq() + 250) << describe(events) << cell.logs();
}

// A thousand stale efforts (one state in two, from cycle 1000 on, answered with an effort claiming
// a state 900 cycles old): every one is rejected and on record, the events summarise them (at
// most one per 100 ms), nothing stops. Realtime may add a few naturally late efforts (an answer
// that came after the next state): on record too, and told apart by how old they are.
TEST(Supervisor, EveryOneOfAThousandStaleEffortsIsOnRecord) {
  Cell cell("sup_rt_stale1000", kData + "/small_delta_rt.pbtxt", kRealtime,
            "kind: OLD_SEQ at_cycle: 1000 every: 2 cycles: 1000 value: 900", 13, kLoopCpu);
  cell.start();
  EXPECT_EQ(cell.finish(60), 0) << cell.logs();
  // How many the controller sent. In realtime it skips a state now and then (it answers only the
  // newest of states that arrive together): not injected. On this VM the host stalls for tens of
  // ms (a run counts 40-odd clock slips, 170 ms in all), and we measured 850-990 of the 1000 in
  // runs alone: the bound asks for most, the exact check is that every one sent is on record.
  const std::string log = cell.log_of("controller");
  const auto at = log.find("faults injected ");
  ASSERT_NE(at, std::string::npos) << log;
  const long long injected = std::stoll(log.substr(at + 16));
  EXPECT_GE(injected, 700) << log;
  EXPECT_LE(injected, 1000);
  long long stale = 0, natural = 0, count = 0;
  unsigned long long first_cycle = 0, last_cycle = 0;
  for (const auto& x : cell.rejections()) {
    if (std::string_view(x.check().c_str()) != "stale_seq") continue;
    EXPECT_EQ(static_cast<long long>(x.count()), ++count) << "a rejection is missing before it";
    if (count == 1) first_cycle = x.state_seq();
    last_cycle = x.state_seq();
    if (x.state_seq() >= x.seq() + 800) {
      ++stale;
      EXPECT_GE(x.seq(), 100u);
      EXPECT_LE(x.seq(), 2098u);
      EXPECT_EQ(x.seq() % 2, 0u);
    } else {
      ++natural;  // a late answer: seconds younger than an injected one
    }
  }
  EXPECT_EQ(stale, injected);
  const auto events = cell.events();
  int stale_events = 0;
  for (const auto& e : events) {
    EXPECT_EQ(e.stop(), msg::STOP_NONE) << describe(events);
    stale_events += e.reason() == msg::REASON_STALE_SEQ;
  }
  // One per 100 ms (50 cycles) at most over the cycles they span, and the closing one.
  EXPECT_GE(stale_events, 2) << describe(events);
  EXPECT_LE(stale_events, static_cast<int>((last_cycle - first_cycle) / 50 + 2))
      << describe(events);
  std::printf(
      "[figure] %lld stale efforts injected, %lld on record (+%lld late answers), %d events\n",
      injected, stale, natural, stale_events);
}

// A controller whose forward kinematics fails (its measurement corrupted from cycle 838 on) says
// "not ready", never a ready zero effort: no zero command reaches the drives (on the Delta, no
// gravity support), and the supervisor treats the silence as a lost controller.
TEST(Supervisor, AControllerWithoutKinematicsIsNotReadyAndLost) {
  constexpr int kFrom = 838;
  Cell cell("sup_rt_fk", kData + "/small_delta_rt.pbtxt", kRealtime,
            "kind: CORRUPT_STATE at_cycle: " + std::to_string(kFrom) + " cycles: 100000", 14,
            kLoopCpu);
  cell.start();
  cell.finish(60);
  const auto rows = cell.rows();
  const auto events = cell.events();
  const auto lost = find_event_text(events, "' lost:");
  ASSERT_TRUE(lost) << describe(events) << cell.logs();
  EXPECT_EQ(lost->stop(), msg::STOP_CAT1);
  EXPECT_GE(lost->seq(), static_cast<unsigned>(kFrom - 1 + kDeadlineCycles));  // 837 answered
  EXPECT_LE(lost->seq(), static_cast<unsigned>(kFrom + kDeadlineCycles + 10));
  // Until the stop, every command the drives got is a computed one (held, never zeroed).
  for (const auto& r : rows) {
    if (r.k < 1 || r.k >= static_cast<long long>(lost->seq())) continue;
    bool all_zero = r.mode == 0;
    for (int i = 0; i < cell.n; ++i) all_zero = all_zero && r.commanded[i] == 0.0;
    ASSERT_FALSE(all_zero) << "a zero effort was commanded at cycle " << r.k;
  }
  int not_ready = 0;
  for (const auto& x : cell.rejections())
    not_ready += std::string_view(x.check().c_str()) == "not_ready" && x.seq() >= kFrom;
  // On record: one per state the controller answered (in realtime it may miss a few states).
  EXPECT_GE(not_ready, kDeadlineCycles / 2);
  expect_within(rows, limits_of(cell));
}

// One effort claiming a state from the far future (seq + 10⁹) is rejected and on record, and it
// does not silence the watchdog: the controller killed a second later is still found lost, within
// effort_deadline_cycles, and the robot gets the controlled stop.
TEST(Supervisor, AnEffortFromTheFutureDoesNotSilenceTheWatchdog) {
  Cell cell("sup_rt_future", kData + "/small_delta_rt.pbtxt", kRealtime,
            "kind: FUTURE_SEQ at_cycle: 500 cycles: 1 value: 1e9", 22, kLoopCpu);
  cell.start();
  ASSERT_TRUE(wait_for_supervisor(cell, "running", 20)) << cell.logs();
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  cell.controller->signal(SIGKILL);
  cell.finish(30);
  const auto events = cell.events();
  const auto lost = find_event_text(events, "' lost:");
  ASSERT_TRUE(lost) << describe(events) << cell.logs();
  EXPECT_EQ(lost->stop(), msg::STOP_CAT1);
  EXPECT_FALSE(find_event_text(events, "drive-side watchdog")) << describe(events);
  int future = 0;
  for (const auto& x : cell.rejections())
    if (std::string_view(x.check().c_str()) == "future_seq") {
      ++future;
      EXPECT_EQ(x.seq(), 500u + 1000000000u);
    }
  EXPECT_EQ(future, 1);
  expect_within(cell.rows(), limits_of(cell));
}

// Nodes on several hosts start in any order. The plant's clock starts once every controller (and
// the plant) holds the trajectory's first window of setpoints, so a trajectory started 1.5 s
// after the others delays the run and the controller never waits for a setpoint. Before, the
// clock started as soon as cycle 0 was answered, with the backlog still arriving: 356 states
// came before their setpoints (each one a missed command: 92 of the first 200 cycles).
TEST(Supervisor, ALateTrajectoryDelaysTheClockInsteadOfStarvingTheController) {
  Cell cell("sup_rt_late_trajectory", kData + "/small_delta_rt.pbtxt", kRealtime, "", 24, kLoopCpu);
  cell.start(1500);
  const int status = cell.finish(40);
  const auto events = cell.events();
  EXPECT_EQ(status, 0) << describe(events) << cell.logs();
  EXPECT_FALSE(find_event_text(events, "' lost:")) << describe(events);
  const std::string controller = cell.log_of("controller");
  EXPECT_NE(controller.find("setpoint underruns 0,"), std::string::npos) << controller;
  expect_within(cell.rows(), limits_of(cell));
}

// Realtime, a composed process runs Cyclone only (Fast DDS 2.9's participants at different
// SCHED_FIFO priorities on one CPU livelocked in one process): on Fast DDS the cell's composed
// process is refused at once, saying why — checked, and true (the test has nothing more to run).
bool refused_unless_cyclone(Cell& cell) {
  const char* backend = std::getenv("PKM_DDS_BACKEND");
  if (backend && std::string(backend) == "cyclone") return false;
  cell.start();
  EXPECT_EQ(cell.nodes.back().wait(), 2);
  EXPECT_NE(cell.log_of("controller").find("a realtime composed process runs Cyclone DDS only"),
            std::string::npos)
      << cell.logs();
  cell.finish(1);
  return true;
}

// Issue 27: a controller composed with the plant and the supervisor (one process, drive_loop)
// fails alone. Its cycle throwing (inject THROW) or stuck in its compute (inject STALL, 2 s) at
// cycle 1000 is a lost controller to the supervisor, as a killed one in its own process is: the
// controlled stop within effort_deadline_cycles, and the drive loop's cycle goes on (the plant
// gets the supervisor's command every cycle: no drive-side watchdog). Disturbed (counted) when
// a host stall stopped the run before the fault.
void a_composed_controller_fails_alone(const std::string& inject, int slot) {
  constexpr long long kFaultAt = 1000;
  Cell cell("composed_" + std::to_string(slot), kData + "/small_delta_rt.pbtxt", kRealtime,
            inject + " at_cycle: " + std::to_string(kFaultAt), slot, kLoopCpu, {},
            /*compose_loop=*/true);
  if (refused_unless_cyclone(cell)) return;
  if (!start_running(cell)) return;  // failed (reported)
  const int plant_status = cell.finish(40);
  const auto rows = cell.rows();
  const auto events = cell.events();
  expect_within(rows, limits_of(cell));
  if (const auto early = stop_before(events, kFaultAt)) {
    note_run(true, std::string("stopped before the fault: ") + early->text().c_str());
    return;
  }
  note_run(false, inject + " in a composed controller");
  const auto lost = find_event_text(events, "' lost:");
  ASSERT_TRUE(lost) << describe(events) << cell.logs();
  EXPECT_STREQ(lost->node().c_str(), "supervisor");
  EXPECT_EQ(lost->stop(), msg::STOP_CAT1);
  EXPECT_GE(static_cast<long long>(lost->seq()), kFaultAt);
  EXPECT_LE(static_cast<long long>(lost->seq()), kFaultAt + kDeadlineCycles + 10);
  std::printf("[figure] %s at cycle %lld in the composed controller: lost at cycle %llu\n",
              inject.c_str(), kFaultAt, static_cast<unsigned long long>(lost->seq()));
  // The plant ran every cycle of the run, each answered by the supervisor (its stop's commands).
  ASSERT_EQ(static_cast<long long>(rows.size()), sample_count_of(cell));
  int fresh = 0;
  for (auto k = static_cast<std::size_t>(kFaultAt); k < rows.size(); ++k) fresh += rows[k].fresh;
  EXPECT_GE(fresh, 0.95 * static_cast<double>(rows.size() - kFaultAt));
  const std::string log = cell.log_of("plant_server");
  EXPECT_EQ(log.find("supervisor lost"), std::string::npos) << log;
  EXPECT_EQ(log.find("drive-side watchdog"), std::string::npos) << log;
  EXPECT_LT(first_torque_off(rows, static_cast<std::size_t>(lost->seq())), rows.size());
  if (inject.find("THROW") != std::string::npos) {
    EXPECT_NE(log.find("[controller] [critical] cycle"), std::string::npos) << log;
    EXPECT_NE(log.find("the component failed: fault injected (THROW)"), std::string::npos) << log;
    EXPECT_EQ(plant_status, 1) << "the process reports its failed component";
  }
}

TEST(Supervisor, AComposedControllerThatThrowsStopsAloneAndTheRobotStops) {
  a_composed_controller_fails_alone("kind: THROW", 21);
}

TEST(Supervisor, AComposedControllerStuckInItsComputeDoesNotStallTheDriveLoop) {
  a_composed_controller_fails_alone("kind: STALL value: 2", 22);
}

// The same stall in a controller that runs inline, in the plant's thread (process
// inline_controllers): the drive loop's thread waits for the law — the price that graph chose.
// Neither watchdog goes with it: the supervisor's own thread, seeing no state for 2 s, stops
// the run (category 0, "plant lost"), and the drives, their supervisor gone, remove torque
// until the end (latched); the stalled law's effort never reaches them.
TEST(Supervisor, AnInlineControllerStuckInItsComputeIsAStopWithTorqueOff) {
  constexpr long long kFaultAt = 1000;
  Cell cell("composed_inline", kData + "/small_delta_rt.pbtxt", kRealtime,
            "kind: STALL value: 2 at_cycle: " + std::to_string(kFaultAt), 23, kLoopCpu, {},
            /*compose_loop=*/true, /*inline_loop=*/true);
  if (refused_unless_cyclone(cell)) return;
  if (!start_running(cell)) return;  // failed (reported)
  cell.finish(40);
  const auto rows = cell.rows();
  const auto events = cell.events();
  expect_within(rows, limits_of(cell));
  if (const auto early = stop_before(events, kFaultAt)) {
    note_run(true, std::string("stopped before the stall: ") + early->text().c_str());
    return;
  }
  note_run(false, "STALL in an inline controller");
  const auto lost = find_event_text(events, "plant lost");
  ASSERT_TRUE(lost) << describe(events) << cell.logs();
  EXPECT_STREQ(lost->node().c_str(), "supervisor");
  EXPECT_EQ(lost->stop(), msg::STOP_CAT0);
  EXPECT_EQ(static_cast<long long>(lost->seq()), kFaultAt);
  // Torque off (by the drives: the commands stopped with the supervisor) from then on.
  std::size_t off = static_cast<std::size_t>(kFaultAt);
  while (off < rows.size() && !std::all_of(rows[off].applied.begin(), rows[off].applied.end(),
                                           [](double x) { return x == 0.0; }))
    ++off;
  ASSERT_LT(off, rows.size()) << describe(events);
  EXPECT_LE(static_cast<long long>(off), kFaultAt + kHoldCycles + 10) << describe(events);
  for (std::size_t k = off; k < rows.size(); ++k)
    for (double x : rows[k].applied) ASSERT_EQ(x, 0.0) << "torque back at cycle " << k;
  std::printf(
      "[figure] a 2 s stall of an inline controller at cycle %lld: the supervisor's stop "
      "at cycle %llu, torque off from cycle %zu to the end\n",
      kFaultAt, static_cast<unsigned long long>(lost->seq()), off);
}

TEST(Supervisor, RealtimeKilledControllerLeadsToAControlledStop) {
  controller_loss_stops_the_robot(SIGKILL, 9);
}

TEST(Supervisor, RealtimeFrozenControllerLeadsToAControlledStop) {
  controller_loss_stops_the_robot(SIGSTOP, 10);
}

// The effort deadline and the failover wait (the graph's default: 20 ms = 10 cycles at 500 Hz) of
// the take-over tests' graphs.
constexpr int kShortDeadline = 45, kFailoverAfter = 10;

// A realtime take-over by the standby of a run whose active controller ("controller") was lost
// by a fault the test injected at state `fault`: the failover's cycle and the old controller's
// last answer the plant got before it. Every run is checked for what a failover must be — one
// failover to 'standby', no stop, the plant ok. `checked`: the failover came with the fault, within
// the watchdog's cycles of the old controller's last answer. `disturbed`: it came before the fault
// (a silence of the active controller the test did not inject), which the recording shows as the
// old controller answering again after the failover; nothing is then said of the fault.
struct TakeOver {
  enum Result { kChecked, kDisturbed, kFailed } result = kFailed;
  long long at = -1, last = -1;
};
TakeOver check_take_over(int plant_status, const std::vector<Row>& rows,
                         const std::vector<msg::Event>& events, const RunTimeline& timeline,
                         long long fault, const char* what) {
  TakeOver t;
  const auto failover = find_event(events, msg::REASON_FAILOVER);
  EXPECT_TRUE(failover) << describe(events);
  if (!failover) return t;
  EXPECT_EQ(plant_status, 0);
  for (const auto& e : events) EXPECT_EQ(e.stop(), msg::STOP_NONE) << describe(events);
  EXPECT_NE(std::string(failover->text()).find("failover to 'standby'"), std::string::npos);
  t.at = static_cast<long long>(failover->seq());
  for (const auto& r : rows)  // the old controller's last answer the plant got
    if (r.fresh && r.mode == 0 && r.k < t.at) t.last = r.k;
  if (t.at < fault) {
    note_run(true,
             "failover at cycle " + std::to_string(t.at) + " (" + failover->text().c_str() +
                 "), before the " + what + " at cycle " + std::to_string(fault) +
                 (timeline.answered_after("c0", t.at) ? "; the controller answered again" : ""));
    t.result = TakeOver::kDisturbed;
    return t;
  }
  note_run(false, std::string(what) + " at cycle " + std::to_string(fault) + ", failover at " +
                      std::to_string(t.at));
  EXPECT_LE(t.at, t.last + kShortDeadline + 10) << "within the watchdog's cycles";
  t.result = TakeOver::kChecked;
  return t;
}

// The run after a take-over, checked or disturbed: complete, tracking (RMSE_T within 1.5× of the
// in-process run), still on the standby at the end. Returns the RMSE_T ratio.
double expect_completed_on_the_standby(const Cell& cell, const std::vector<Row>& rows,
                                       const pkm::scenarios::Scenario& scenario,
                                       const pkm::scenarios::ScenarioResult& reference) {
  EXPECT_EQ(static_cast<int>(rows.size()), reference.controllers[0].run.samples);
  const auto results = recorded<msg::RunResult>(cell.dir + "/run.mcap", "result");
  EXPECT_EQ(results.size(), 1u);
  double ratio = 0;
  if (!results.empty()) {
    EXPECT_FALSE(results[0].fault());
    ratio = results[0].rmse_translation_mm() / reference.controllers[0].run.rmse_translation_mm;
    EXPECT_LE(ratio, 1.5) << scenario.spec().name();
  }
  const std::string detail = last_status_detail(cell.dir + "/run.mcap", "supervisor");
  EXPECT_NE(detail.find("active=standby"), std::string::npos) << detail;
  expect_within(rows, limits_of(cell));
  return ratio;
}

// Issue 13 in real time: the cell with a hot standby ("standby", the same law as "c0", its own
// process). The active controller is killed (-9) or frozen (SIGSTOP, continued 0.4 s later) 2 s
// into the run: the supervisor fails over within the watchdog's cycles, no stop, the run
// completes, RMSE_T within 1.5× of the in-process run, and the largest step between consecutive
// commands around the take-over is no larger than the largest of the run before the fault. A
// continued controller does not take the machine back.
void standby_takes_over(int signal, int slot) {
  std::string extra = kRealtimeShortHold;
  extra.replace(extra.find("supervisor { "), 13, "supervisor { failover: [\"standby\"] ");
  extra +=
      "\nnode { name: \"standby\" kind: CONTROLLER controller: 0 controller_id: \"standby\" "
      "cpu: " +
      std::to_string(kLoopCpu) + " }";
  Cell cell("sup_rt_failover_" + std::to_string(signal), kData + "/small_delta_rt.pbtxt", extra, "",
            slot, kLoopCpu);
  Process standby(program("controller") + " --graph " + cell.graph + " --node standby",
                  cell.dir + "/standby.log");
  if (!start_running(cell)) return;  // failed (reported)
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  const auto signalled_at = steady_now_ns();
  cell.controller->signal(signal);
  if (signal == SIGSTOP) {
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    cell.controller->signal(SIGCONT);
  }
  const int plant_status = cell.finish(30);
  EXPECT_EQ(standby.wait(), 0);
  const auto rows = cell.rows();
  const auto events = cell.events();
  const RunTimeline timeline(cell.dir + "/run.mcap");
  const auto take_over = check_take_over(plant_status, rows, events, timeline,
                                         timeline.seq_at(signalled_at), "signal");
  if (take_over.result == TakeOver::kFailed) return;
  const auto scenario = pkm::scenarios::Scenario::load(kData + "/small_delta_rt.pbtxt");
  const auto reference = scenario.run(cell.dir + "/in_process");
  const double ratio = expect_completed_on_the_standby(cell, rows, scenario, reference);
  if (take_over.result == TakeOver::kDisturbed) return;
  const long long at = take_over.at, last = take_over.last;
  // The drives' command cycle by cycle (fresh, or the last one held: its law's feedback on their
  // measurement). The take-over follows a few unanswered states, and the standby's first command
  // continues what the drives apply (the supervisor hands over from the held command as the
  // drives evaluate it); what follows is the law correcting the error the blind cycles left plus
  // the hand-over's decay. Against the fault-free (in-process) run cycle by cycle, what the
  // take-over adds to a step is bounded by the fault-free run's largest step, as in lockstep.
  auto largest_step_of_rows = [&](long long from, long long to) {
    double worst = 0;
    for (long long k = std::max(1LL, from); k < std::min<long long>(to, rows.size()); ++k)
      for (int i = 0; i < cell.n; ++i)
        worst = std::max(worst, std::abs(rows[k].commanded[i] - rows[k - 1].commanded[i]));
    return worst;
  };
  const double bump = largest_step_of_rows(at - 5, at + 50), before = largest_step_of_rows(1, last);
  const auto ff = in_process_efforts(cell.dir + "/in_process/" + scenario.spec().name() + "_" +
                                         reference.controllers[0].label + ".csv",
                                     cell.n);
  const double fault_free = largest_step(ff), added = added_step(rows, ff, at - 5, at + 50);
  EXPECT_LE(added, fault_free) << "the take-over adds more than a fault-free step";
  std::printf(
      "[figure] %s at cycle %lld: failover at %lld, RMSE_T %.2f× the in-process run, largest step "
      "around the take-over %.4f (before the fault %.4f, in-process run's largest %.4f), adds at "
      "most %.4f to a cycle's step\n",
      signal == SIGKILL ? "killed" : "frozen", last, at, ratio, bump, before, fault_free, added);
}

TEST(Supervisor, RealtimeKilledControllerFailsOverToTheStandby) {
  standby_takes_over(SIGKILL, 14);
}

TEST(Supervisor, RealtimeFrozenControllerFailsOverAndDoesNotTakeTheMachineBack) {
  standby_takes_over(SIGSTOP, 15);
}

// The supervisor is killed 2 s into the run: the drives remove torque within hold_cycles of its
// last command, and it stays off. Disturbed (counted) when the supervisor had stopped before it
// was killed (a watchdog on a host stall): torque is off then already, and must stay off.
void killed_supervisor_makes_the_plant_remove_torque() {
  Cell cell("sup_rt_kill_sup", kData + "/small_delta_rt.pbtxt", kRealtimeShortHold, "", 11,
            kLoopCpu);
  if (!start_running(cell)) return;  // failed (reported)
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  const auto killed_at = steady_now_ns();
  cell.nodes[1].signal(SIGKILL);  // trajectory, supervisor, logger, plant_server
  cell.finish(30);
  const auto rows = cell.rows();
  const long long fault = RunTimeline(cell.dir + "/run.mcap").seq_at(killed_at);
  std::size_t last_fresh = 0;
  for (std::size_t k = 0; k < rows.size(); ++k)
    if (rows[k].fresh && rows[k].mode >= 0) last_fresh = k;
  EXPECT_GT(last_fresh, 500u) << cell.logs();
  EXPECT_GT(rows.size(), last_fresh + kDriveHold + 20) << cell.logs();
  if (last_fresh <= 500 || rows.size() <= last_fresh + kDriveHold + 20) return;
  std::size_t zero_from = rows.size();
  for (std::size_t k = last_fresh + 1; k < rows.size() && zero_from == rows.size(); ++k)
    if (std::all_of(rows[k].applied.begin(), rows[k].applied.end(),
                    [](double x) { return x == 0.0; }))
      zero_from = k;
  for (std::size_t k = zero_from; k < rows.size(); ++k)
    for (double x : rows[k].applied) EXPECT_EQ(x, 0.0) << "torque back at cycle " << k;
  EXPECT_LT(zero_from, rows.size()) << "torque never went off";
  if (const auto early = stop_before(cell.events(), fault); early || rows[last_fresh].mode != 0) {
    note_run(true, "the supervisor had stopped before it was killed at cycle " +
                       std::to_string(fault) +
                       (early ? std::string(": ") + early->text().c_str() : std::string()));
    return;
  }
  note_run(false, "supervisor killed at cycle " + std::to_string(fault));
  std::printf("[figure] supervisor killed after cycle %zu: torque off %zu cycles later\n",
              last_fresh, zero_from - last_fresh);
  // hold_cycles held, the deciding cycle and the drives' one-sample delay, at most
  EXPECT_LE(zero_from - last_fresh, static_cast<std::size_t>(kDriveHold + 2));
  const std::string plant_log = read_text(cell.dir + "/plant_server.log");
  EXPECT_TRUE(plant_log.find("supervisor lost") != std::string::npos ||
              plant_log.find("drive-side watchdog") != std::string::npos)
      << plant_log;
}

TEST(Supervisor, RealtimeKilledSupervisorMakesThePlantRemoveTorque) {
  killed_supervisor_makes_the_plant_remove_torque();
}

// The drives' watchdog latches, as a drive's fault state does: a supervisor frozen past
// hold_cycles (SIGSTOP 0.4 s, then SIGCONT) finds the drives torque-off, and they stay off though
// its commands come back; the supervisor learns of it from the state and stops. Only a reset
// brings torque back, after the supervisor's fault reset has cleared the drives' latch.
TEST(Supervisor, TheDrivesWatchdogLatchesUntilAReset) {
  Cell cell("sup_rt_latch", kData + "/small_delta_rt.pbtxt", kRealtimeShortHold, "", 18, kLoopCpu);
  cell.start();
  ASSERT_TRUE(wait_for_supervisor(cell, "running", 20)) << cell.logs();
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  auto& supervisor = cell.nodes[1];  // trajectory, supervisor, logger, plant_server
  supervisor.signal(SIGSTOP);
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  supervisor.signal(SIGCONT);
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  int status = -1;
  const std::string reset = pkmctl("reset --graph " + cell.graph, &status);
  EXPECT_EQ(status, 0) << reset;
  EXPECT_NE(reset.find("resetting the drives' fault"), std::string::npos) << reset;
  cell.finish(30);
  const auto rows = cell.rows();
  const auto events = cell.events();
  auto latched = find_event_text(events, "drive-side watchdog");
  if (!latched) latched = find_event_text(events, "supervisor lost");
  const auto learned = find_event_text(events, "the drives removed torque");
  const auto back = find_event_text(events, ": running (segment");  // the resume cycle
  ASSERT_TRUE(latched && learned && back) << describe(events) << cell.logs();
  EXPECT_EQ(back->reason(), msg::REASON_RESUMED) << describe(events);
  EXPECT_STREQ(learned->node().c_str(), "supervisor");
  EXPECT_NE(std::string(back->text().c_str()).find("reset by pkmctl"), std::string::npos)
      << describe(events);
  ASSERT_LT(latched->seq(), back->seq()) << describe(events);
  ASSERT_LT(back->seq() + 10, rows.size());
  // From the drives' torque off to the resume: no torque, although commands came back (the
  // resume's own cycle runs: its command is the controller's).
  int fresh = 0;
  for (auto k = latched->seq() + 1; k < back->seq(); ++k) {
    fresh += rows[k].fresh;
    for (double x : rows[k].applied) ASSERT_EQ(x, 0.0) << "torque back at cycle " << k;
  }
  EXPECT_GT(fresh, 100) << "the supervisor's commands did not come back before the reset";
  // While stopped, the controller's efforts are on record as such, not as bad efforts.
  // Counted from the freeze (the drives' watchdog fires kDriveHold cycles into it) to the reset:
  // elsewhere in the run, late answers of a noisy host are stale too (seen: 88 in a whole run on
  // a clean clone, most away from the freeze).
  int stale = 0, stopped = 0, stale_elsewhere = 0;
  const auto freeze = latched->seq() > kDriveHold + 10 ? latched->seq() - kDriveHold - 10 : 0;
  for (const auto& x : cell.rejections()) {
    const bool in_window = x.seq() >= freeze && x.seq() <= back->seq();
    const bool is_stale = std::string_view(x.check().c_str()) == "stale_seq";
    stale += is_stale && in_window;
    stale_elsewhere += is_stale && !in_window;
    stopped += std::string_view(x.check().c_str()) == "stopped";
  }
  std::printf("[figure] stale efforts: %d from the freeze to the reset, %d elsewhere\n", stale,
              stale_elsewhere);
  EXPECT_GT(stopped, 100);
  // (Late answers around the freeze are stale, up to the supervisor's effort queue, 64 deep;
  // before the fix every effort while stopped was, ~800.)
  EXPECT_LE(stale, 64 + 10);
  // After it, torque again.
  bool torque = false;
  for (auto k = back->seq() + 1; k < rows.size() && !torque; ++k)
    for (double x : rows[k].applied) torque = torque || x != 0.0;
  EXPECT_TRUE(torque) << describe(events);
  std::printf("[figure] drives off at cycle %llu, commands back, reset at cycle %llu\n",
              static_cast<unsigned long long>(latched->seq()),
              static_cast<unsigned long long>(back->seq()));
  expect_within(rows, limits_of(cell));
}

// A stall of the plant's own process (SIGSTOP 300 ms, as a descheduled vCPU does to it): its
// simulated clock slips over the gap instead of racing through 150 cycles with no time for
// their commands, so no watchdog fires and the commands are back at once.
TEST(Supervisor, RealtimeStalledPlantSlipsItsClockAndNoWatchdogFires) {
  Cell cell("sup_rt_stall", kData + "/small_delta_rt.pbtxt", kRealtime, "", 13, kLoopCpu);
  cell.start();
  ASSERT_TRUE(wait_for_supervisor(cell, "running", 20)) << cell.logs();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  auto& plant = cell.nodes.back();  // trajectory, supervisor, logger, plant_server
  plant.signal(SIGSTOP);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  plant.signal(SIGCONT);
  EXPECT_EQ(cell.finish(30), 0) << cell.logs();
  const std::string summary = read_text(cell.dir + "/plant_server.log.out");
  long long slips = -1;
  double slipped_ms = -1;
  const auto at = summary.find("\"clock_slips\": ");
  ASSERT_NE(at, std::string::npos) << summary;
  std::sscanf(summary.c_str() + at, "\"clock_slips\": %lld, \"slipped_ms\": %lf", &slips,
              &slipped_ms);
  std::printf("[figure] plant stopped 300 ms: %lld clock slips, %.1f ms slipped in all\n", slips,
              slipped_ms);
  EXPECT_GE(slips, 1);
  EXPECT_GE(slipped_ms, 250.0);
  const auto events = cell.events();
  for (const auto& e : events)
    EXPECT_EQ(e.stop(), msg::STOP_NONE) << "a watchdog fired:\n" << describe(events);
  long long streak = 0, longest = 0;
  for (const auto& r : cell.rows()) {
    streak = r.fresh ? 0 : streak + 1;
    longest = std::max(longest, streak);
  }
  std::printf("[figure] longest run of missed commands: %lld cycles\n", longest);
  EXPECT_LT(longest, kDeadlineCycles / 2);
}

}  // namespace

namespace {

using namespace pkm::cell::testing;

// The realtime Delta of 10 s through `pkmctl launch`: its graph in `dir` on a private domain.
std::string ten_second_graph(const std::string& dir, int slot, const std::string& prefix) {
  return write_graph(dir, kData + "/delta_realtime_10s.pbtxt", private_domain(slot), prefix,
                     "mode: REALTIME supervisor { effort_deadline_cycles: 150 workspace { box_min: "
                     "[-0.5, -0.5, -0.8] box_max: [0.5, 0.5, -0.1] } } plant { hold_cycles: 300 }");
}

// The whole cell through `pkmctl launch` in realtime at 1 kHz for 10 s: it completes, every node
// exits 0 and reports its cycles and deadline misses, and the summary has the latency figures.
TEST(RealtimeCell, TenSecondsAt1kHzCompleteWithEveryNodesDeadlineMisses) {
  const std::string dir = test_dir("rt_10s");
  const std::string graph = ten_second_graph(dir, 12, "rt10/");
  int status = -1;
  const std::string out = pkmctl("launch " + graph + " --json", &status);
  const auto report = pkm_test::launch_report(out);
  ASSERT_TRUE(report.is_object()) << out;
  // Completion and a true report are what this checks. Whether realtime holds on this host is
  // issue 11's: a run that a watchdog stopped (a starved trajectory or controller) must say so
  // (exit 1, the stop named), and still complete.
  EXPECT_EQ(status, report["stop"].is_null() ? 0 : 1) << out;
  if (!report["stop"].is_null())
    std::printf("[figure] the run ended in a stop: %s\n", report["stop"].dump().c_str());
  for (const char* node : {"trajectory", "controller", "supervisor", "logger", "plant_server"}) {
    const auto n = pkm_test::node_of(report, node);
    ASSERT_TRUE(n.is_object()) << node << "\n" << out;
    EXPECT_EQ(n["exit"], 0) << node;
    EXPECT_TRUE(n["deadline_misses"].is_number()) << node;
    std::printf("[figure] %s: %s\n", node, n.dump().c_str());
  }
  // 10 s of whole pick-and-place passes (1.2 s each): 9 passes, 10.8 s, 10 801 samples.
  EXPECT_EQ(report["plant"]["samples"], 10801) << out;
  EXPECT_GT(report["latency_us"]["count"].get<long long>(), 0) << out;
  std::printf("[figure] latency_us %s\n", report["latency_us"].dump().c_str());
}

// The main job's graph in real time on a private domain, with a standby running one's own law:
// examples/controller_plugin's my_pd, in the place of the scenario's controller 0 (RISE, the
// baseline the graph does not run).
std::string main_job_with_plugin_standby(const std::string& dir, int domain) {
  const std::string graph_dir = PKM_GRAPH_DIR;
  std::string graph = read_text(graph_dir + "/exp6_delta_cell.pbtxt");
  const std::string scenario_line = "scenario_file: \"";
  const auto at = graph.find(scenario_line) + scenario_line.size();
  const auto end = graph.find('"', at);
  std::string scenario = read_text(graph_dir + "/" + graph.substr(at, end - at));
  const auto first = scenario.find("controller {");
  const auto second = scenario.find("controller {", first + 1);
  scenario.replace(first, second - first,
                   std::string("controller { label: \"my PD\" law: \"my_pd\" plugin: \"") +
                       my_pd_plugin() +
                       "\" parameter { name: \"kp\" value: 400 } parameter { name: \"kd\" "
                       "value: 3 } }\n");
  std::ofstream(dir + "/scenario.pbtxt") << scenario;
  graph.replace(at, end - at, dir + "/scenario.pbtxt");
  graph.replace(graph.find("mode: LOCKSTEP"), 14, "mode: REALTIME");
  const auto dds = graph.find("dds {");
  graph.replace(dds, graph.find('}', dds) + 1 - dds,
                "dds { domain: " + std::to_string(domain) + " prefix: \"rt_plugin/\" }");
  graph +=
      "node { name: \"ctrl.my_pd\" kind: CONTROLLER controller: 0 controller_id: \"my_pd\" }\n";
  std::ofstream(dir + "/graph.pbtxt") << graph;
  return dir + "/graph.pbtxt";
}

// Issue 30: one's own law swapped into the main job (Delta, 1 kHz, five processes) in real time
// and back: `pkmctl swap my_pd` 3 s into the run, `pkmctl swap arise` 4 s later; the run ends
// without a stop, on the built-in law, its whole length scored. Disturbed (counted) when a host
// stall stopped the run before the first swap.
TEST(RealtimeCell, APluginLawIsSwappedIntoTheMainJobAndBackInRealTime) {
  const std::string dir = test_dir("rt_plugin_swap");
  const std::string graph = main_job_with_plugin_standby(dir, private_domain(14));
  const pid_t launch = fork();
  if (launch == 0) {
    const std::string command = "cd " + dir + " && exec " + PKMCTL + " launch " + graph +
                                " --json > launch.json 2> launch.err";
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  std::string said;
  const bool up = supervisor_running(graph, 60, &said);
  EXPECT_TRUE(up) << said;
  int in = -1, back = -1;
  if (up) {
    std::this_thread::sleep_for(std::chrono::seconds(3));
    const std::string in_out = pkmctl("swap my_pd --graph " + graph, &in);
    EXPECT_EQ(in, 0) << in_out;
    std::this_thread::sleep_for(std::chrono::seconds(4));
    const std::string back_out = pkmctl("swap arise --graph " + graph, &back);
    EXPECT_EQ(back, 0) << back_out;
  }
  int status = 0;
  waitpid(launch, &status, 0);
  const std::string out = read_text(dir + "/launch.json");
  const auto report = pkm_test::launch_report(out);
  ASSERT_TRUE(report.is_object()) << out << read_text(dir + "/launch.err");
  const std::string mcap = dir + "/" + report["run_dir"].get<std::string>() + "/run.mcap";
  const auto events = recorded_events(mcap);
  std::vector<long long> swaps;
  for (const auto& e : events)
    if (e.reason() == msg::REASON_SWAP) swaps.push_back(static_cast<long long>(e.seq()));
  if (const auto early = stop_before(events, swaps.empty() ? LLONG_MAX : swaps.front());
      early && swaps.size() < 2) {
    note_run(true, "stopped at cycle " + std::to_string(early->seq()) + " (" +
                       early->text().c_str() + "), before the swaps");
    return;
  }
  note_run(false, "swaps at " + (swaps.empty() ? std::string("none") : std::to_string(swaps[0])));
  EXPECT_EQ(WEXITSTATUS(status), 0) << out;
  EXPECT_EQ(report["ok"], true) << out;
  EXPECT_TRUE(report["stop"].is_null()) << out;
  ASSERT_EQ(swaps.size(), 2u) << describe(events);
  EXPECT_EQ(report["active"]["controller"], "arise") << out;
  EXPECT_EQ(report["plant"]["samples"], 20401) << out;
  std::printf(
      "[figure] main job in real time: my_pd swapped in at cycle %lld, back to arise at %lld; "
      "RMSE_T %.4f mm, %lld missed commands, no stop\n",
      swaps[0], swaps[1], report["plant"]["rmse_translation_mm"].get<double>(),
      report["plant"]["missed_commands"].get<long long>());
}

// The three hosts of the partition tests: the drives' (plant_server, supervisor), the active
// controller's, and the trajectory's and logger's.
const std::map<std::string, std::string> kThreeHosts = {{"plant_server", "a"},
                                                        {"supervisor", "a"},
                                                        {"controller", "b"},
                                                        {"trajectory", "c"},
                                                        {"logger", "c"}};

// The small realtime Delta, 12 s: a run that goes on well past a 1 s partition and its heal.
std::string twelve_second_scenario() {
  const std::string scenario = test_dir("partition_scenario") + "/small_delta_rt_12s.pbtxt";
  std::string text = read_text(kData + "/small_delta_rt.pbtxt");
  text.replace(text.find("duration_s: 6"), 13, "duration_s: 12");
  std::ofstream(scenario) << text;
  return scenario;
}

std::string host_sections(const NetnsHosts& hosts) {
  std::string text;
  for (const std::string h : {"a", "b", "c"})
    text += " host { name: \"" + h + "\" address: \"" + hosts.address(h) + "\" }";
  return text;
}

// Issue 12, a partition: the graph on three hosts (network namespaces the test makes), the
// controller's host cut off from the drives' host mid-run for 1 s. The supervisor declares the
// controller lost and makes its controlled stop (category 1, then torque off); healing the link
// brings the controller back (it answers states again) but not motion: the stop latches until a
// reset. Disturbed (counted) when a host stall had stopped the run before the cut: the stop must
// still latch through the partition and its heal.
void a_partition_stops_the_robot() {
  NetnsHosts hosts({"a", "b", "c"});
  ASSERT_TRUE(hosts.ok()) << hosts.why();
  const auto& placement = kThreeHosts;
  const std::string host_text = host_sections(hosts);
  const std::string scenario = twelve_second_scenario();
  Cell cell("partition", scenario, kRealtimeShortHold + host_text, "", 13, kLoopCpu, placement);
  cell.on_host = [&](const std::string& program) { return hosts.exec(placement.at(program)); };
  cell.pkmctl_host = "a";  // the operator at the drives' host
  cell.pkmctl_prefix = hosts.exec("a");
  if (!start_running(cell)) return;  // failed (reported)
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const auto cut_at = steady_now_ns();
  hosts.set_link("b", false);
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  // A trip's stop is a fault until a reset (a requested stop would say "stopped").
  const bool stopped_while_cut = wait_for_supervisor(cell, "fault", 2);
  hosts.set_link("b", true);
  const auto healed_at = steady_now_ns();
  // Healed: the controller hears the plant again (its status advances) …
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  cell.finish(30);
  const auto rows = cell.rows();
  const auto events = cell.events();
  const long long cut = RunTimeline(cell.dir + "/run.mcap").seq_at(cut_at);
  expect_within(rows, limits_of(cell));
  EXPECT_TRUE(stopped_while_cut) << describe(events);
  // … but motion does not come back: no stop event is cleared, torque stays off to the end. The
  // supervisor's statuses after the heal, as the logger recorded them (a participant there all
  // along: a new `pkmctl status` 1.5 s after the heal missed the supervisor, on both vendors in
  // one suite run — a newcomer's discovery after a heal, not the supervisor, is what it measured).
  const long long healed = RunTimeline(cell.dir + "/run.mcap").seq_at(healed_at);
  int after_heal = 0, faulted = 0, lost_cause = 0;
  for (const auto& x : recorded<msg::NodeStatus>(cell.dir + "/run.mcap", "status")) {
    if (std::string(x.node().c_str()) != "supervisor" ||
        static_cast<long long>(x.cycle()) <= healed)
      continue;
    ++after_heal;
    faulted += x.state() == msg::NODE_FAULT;
    lost_cause +=
        std::string(x.detail().c_str()).find("fault=controller_lost") != std::string::npos;
  }
  EXPECT_GT(after_heal, 0) << "no supervisor status recorded after the heal (cycle " << healed
                           << ")";
  EXPECT_EQ(faulted, after_heal) << "the supervisor left its fault without a reset";
  ASSERT_FALSE(rows.empty());
  for (double x : rows.back().applied) EXPECT_EQ(x, 0.0) << "torque at the end of the run";
  if (const auto early = stop_before(events, cut)) {
    note_run(true, "stopped at cycle " + std::to_string(early->seq()) + " (" +
                       early->text().c_str() + "), before the cut at cycle " + std::to_string(cut));
    return;
  }
  const auto lost = find_event_text(events, "' lost:");
  EXPECT_TRUE(lost) << describe(events) << cell.logs();
  if (!lost) return;
  note_run(false, "cut at cycle " + std::to_string(cut) + ", lost at cycle " +
                      std::to_string(lost->seq()));
  EXPECT_STREQ(lost->node().c_str(), "supervisor");
  EXPECT_EQ(lost->stop(), msg::STOP_CAT1);
  EXPECT_EQ(lost_cause, after_heal) << "the supervisor's fault is not the lost controller";
  // The controller answers states again after the heal: its own status, as the logger (a
  // participant that was there all along, not a newcomer still discovering) recorded it, goes
  // on past the stop. (Asked of a new `pkmctl status` 1.5 s after the heal, the controller on the
  // other host was missing once under CI load: a newcomer's discovery across hosts, not the
  // controller, is what that measured.)
  const unsigned long long controller_cycle =
      last_recorded_cycle(cell.dir + "/run.mcap", "controller");
  EXPECT_GT(controller_cycle, lost->seq() + 1000) << "the controller is back after the heal";
  std::printf(
      "[figure] after the heal: the controller answered states up to cycle %llu, the supervisor "
      "still stopped\n",
      controller_cycle);
  const std::size_t off = first_torque_off(rows, static_cast<std::size_t>(lost->seq()));
  EXPECT_LT(off, rows.size()) << describe(events);
  bool back = false;
  for (std::size_t k = off; k < rows.size() && !back; ++k)
    for (double x : rows[k].applied) back |= x != 0.0;
  EXPECT_FALSE(back) << "torque came back without a reset";
  if (off >= rows.size()) return;
  std::printf(
      "[figure] partition of host b at cycle %lld: controller lost at cycle %llu (%s), torque "
      "off from cycle %lld to the end (%zu cycles); healed 1 s later, still stopped\n",
      cut, static_cast<unsigned long long>(lost->seq()), lost->text().c_str(), rows[off].k,
      rows.size() - off);
}

TEST(MultiHostCell, APartitionLosesTheControllerAndHealingDoesNotResumeMotion) {
  a_partition_stops_the_robot();
}

// Issue 13 across hosts: the same partition of the active controller's host b, now with a hot
// standby on host c (`failover: ["standby"]`). The supervisor hands the machine to the standby
// within the watchdog's cycles of the last answer it got from b — no stop, the run completes and
// tracks (RMSE_T within 1.5× of the in-process run) — and the healed controller, answering again,
// does not take the machine back. Issue 25: the active controller also stalls 10 ms on state
// kStallAt, long before the cut (a start-up stall, injected: the failover default of 3 cycles
// took the machine from it there). No failover may come with that stall; one before the cut
// elsewhere is a stall the test did not inject: disturbed, counted.
constexpr long long kStallAt = 400;
void a_partition_fails_over_to_the_standby_on_another_host() {
  NetnsHosts hosts({"a", "b", "c"});
  ASSERT_TRUE(hosts.ok()) << hosts.why();
  const auto& placement = kThreeHosts;
  std::string extra = kRealtimeShortHold + host_sections(hosts);
  extra.replace(extra.find("supervisor { "), 13, "supervisor { failover: [\"standby\"] ");
  extra +=
      "\nnode { name: \"standby\" kind: CONTROLLER controller: 0 controller_id: \"standby\" "
      "host: \"c\" }";
  const std::string scenario = twelve_second_scenario();
  Cell cell("partition_failover", scenario, extra,
            "kind: STALL at_cycle: " + std::to_string(kStallAt) + " value: 0.01", 16, kLoopCpu,
            placement);
  cell.on_host = [&](const std::string& program) { return hosts.exec(placement.at(program)); };
  cell.pkmctl_host = "a";
  cell.pkmctl_prefix = hosts.exec("a");
  Process standby(
      hosts.exec("c") + program("controller") + " --graph " + cell.graph + " --node standby",
      cell.dir + "/standby.log");
  if (!start_running(cell)) return;  // failed (reported)
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const auto cut_at = steady_now_ns();
  hosts.set_link("b", false);
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  hosts.set_link("b", true);
  const int plant_status = cell.finish(30);
  EXPECT_EQ(standby.wait(), 0);
  const auto rows = cell.rows();
  const auto events = cell.events();
  const RunTimeline timeline(cell.dir + "/run.mcap");
  const long long cut = timeline.seq_at(cut_at);
  ASSERT_GT(cut, kStallAt + 100) << "the cut came before the stall: the test is wrong";
  EXPECT_NE(cell.log_of("controller").find("fault injected (STALL)"), std::string::npos);
  if (const auto f = find_event(events, msg::REASON_FAILOVER)) {
    EXPECT_FALSE(static_cast<long long>(f->seq()) >= kStallAt &&
                 static_cast<long long>(f->seq()) <= kStallAt + 5 + kFailoverAfter + 30)
        << "the failover came with the injected 10 ms stall at cycle " << kStallAt << ":\n"
        << describe(events);
  }
  const auto take_over = check_take_over(plant_status, rows, events, timeline, cut, "partition");
  if (take_over.result == TakeOver::kFailed) return;
  const auto loaded = pkm::scenarios::Scenario::load(scenario);
  const double ratio = expect_completed_on_the_standby(cell, rows, loaded, loaded.run());
  // Healed, the old controller answers again (its status in the logger's recording goes on) but
  // the supervisor stays on the standby, on the other host.
  const unsigned long long controller_cycle =
      last_recorded_cycle(cell.dir + "/run.mcap", "controller");
  EXPECT_GT(controller_cycle, static_cast<unsigned long long>(take_over.at) + 1000)
      << "the controller is back after the heal";
  std::printf(
      "[figure] partition of host b at cycle %lld: its last answer at cycle %lld, failover to "
      "the standby on host c at %lld, RMSE_T %.2f× the in-process run; healed, the controller "
      "answered up to cycle %llu\n",
      cut, take_over.last, take_over.at, ratio, controller_cycle);
}

TEST(MultiHostCell, APartitionOfTheActiveControllersHostFailsOverToAStandbyOnAnother) {
  a_partition_fails_over_to_the_standby_on_another_host();
}

}  // namespace

namespace {

using namespace pkm::cell::testing;

// Issue 29 item 4: a moving realtime cell whose supervisor's or plant's process gets SIGTERM (as
// `systemctl stop` and Ctrl-C of `pkmctl launch` give them) comes to rest first — a category 1
// stop through the supervisor, on record (REASON_SHUTDOWN) — and only then is torque off and the
// run over: the plant ends its run early (exit 1: not what was asked), having recorded every
// cycle up to the end. Disturbed (counted) when a host stall had stopped the run before.
void the_cell_ends_at_rest(const std::string& program, int slot) {
  Cell cell("sup_rt_end_" + program, kData + "/small_delta_rt.pbtxt", kRealtime, "", slot,
            kLoopCpu);
  if (!start_running(cell)) return;  // failed (reported)
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const auto signalled_at = steady_now_ns();
  const int index = program == "supervisor" ? 1 : 3;  // Cell::start's order
  kill(cell.nodes[index].pid, SIGTERM);
  const int plant_status = cell.finish(30);
  const auto rows = cell.rows();
  const auto events = cell.events();
  const long long signalled = RunTimeline(cell.dir + "/run.mcap").seq_at(signalled_at);
  expect_within(rows, limits_of(cell));
  if (const auto early = stop_before(events, signalled)) {
    note_run(true, std::string("stopped before the signal: ") + early->text().c_str());
    return;
  }
  note_run(false, "SIGTERM to the " + program + " at cycle " + std::to_string(signalled));
  const auto end = find_event(events, msg::REASON_SHUTDOWN);
  ASSERT_TRUE(end) << describe(events) << cell.logs();
  EXPECT_STREQ(end->node().c_str(), "supervisor");
  EXPECT_EQ(end->stop(), msg::STOP_CAT1) << describe(events);
  EXPECT_GE(static_cast<long long>(end->seq()), signalled);
  // Moving when it came (the pick-and-place's dwell is 50 ms: the fastest of the 100 cycles
  // before), at rest when torque went off, and off to the end.
  ASSERT_GT(rows.size(), end->seq() + 1);
  const double dt = 1.0 / pkm::scenarios::Scenario::load(cell.scenario).rate_hz();
  double moving = 0;
  for (std::size_t k = end->seq() - 100; k <= end->seq(); ++k)
    moving = std::max(moving, speed(rows, k, dt, cell.m));
  const std::size_t off = first_torque_off(rows, static_cast<std::size_t>(end->seq()));
  ASSERT_LT(off, rows.size()) << describe(events) << cell.logs();
  const double at_off = speed(rows, off - 1, dt, cell.m);
  EXPECT_GT(moving, 0.05);
  EXPECT_LT(at_off, 0.02) << "torque went off while moving";
  for (std::size_t k = off; k < rows.size(); ++k) EXPECT_EQ(rows[k].mode, kTorqueOff) << k;
  EXPECT_EQ(plant_status, 1) << "a run that ended early is not a success";
  EXPECT_LT(static_cast<long long>(rows.size()), sample_count_of(cell));
  EXPECT_NE(cell.log_of("plant_server").find("the cell is ending and the drives are off"),
            std::string::npos)
      << cell.logs();
  std::printf(
      "[figure] SIGTERM to the %s at cycle %lld: category 1 stop at cycle %llu (speed up to "
      "%.3f m/s before), torque off at cycle %zu at %.4f m/s, the plant's run ended at cycle %zu "
      "of %lld\n",
      program.c_str(), signalled, static_cast<unsigned long long>(end->seq()), moving, off, at_off,
      rows.size(), sample_count_of(cell));
}

// ... and Ctrl-C of `pkmctl launch` of a moving realtime cell: the drive loop's processes first,
// the robot at rest before torque off, the stop on record in the launch's report and in the
// recording (the logger ends after the drive loop), the run reported interrupted (exit 1).
TEST(RealtimeCell, CtrlCOfAMovingCellBringsTheRobotToRestBeforeAnythingEnds) {
  const std::string dir = test_dir("rt_ctrl_c");
  const std::string graph = ten_second_graph(dir, 32, "ctrlc/");
  const pid_t launch = fork();
  if (launch == 0) {
    const std::string cmd = "cd " + dir + " && exec " + std::string(PKMCTL) + " launch " + graph +
                            " --json > " + dir + "/launch.json 2>" + dir + "/launch.err";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), nullptr);
    _exit(127);
  }
  std::string said;
  const bool running = supervisor_running(graph, 30, &said);
  if (running) std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  kill(launch, SIGINT);
  int status = -1;
  waitpid(launch, &status, 0);
  ASSERT_TRUE(running) << said << read_text(dir + "/launch.err");
  const std::string out = read_text(dir + "/launch.json");
  const auto report = pkm_test::launch_report(out);
  ASSERT_TRUE(report.is_object()) << out << read_text(dir + "/launch.err");
  EXPECT_EQ(WEXITSTATUS(status), 1) << "an interrupted run is not a success";
  EXPECT_EQ(report["interrupted"], true);
  EXPECT_EQ(report["ok"], false);
  const std::string run_dir = dir + "/" + report["run_dir"].get<std::string>();  // launch's cwd
  const auto recorded = recorded_events(run_dir + "/run.mcap");
  const auto end = find_event(recorded, msg::REASON_SHUTDOWN);
  ASSERT_TRUE(end) << "the logger did not record the stop: " << describe(recorded) << out;
  EXPECT_EQ(end->stop(), msg::STOP_CAT1);
  bool reported = false;
  for (const auto& e : report["events"])
    reported = reported || (e["reason"] == static_cast<int>(msg::REASON_SHUTDOWN) &&
                            e["stop"] == static_cast<int>(msg::STOP_CAT1));
  EXPECT_TRUE(reported) << out;
  const auto rows = read_record(run_dir + "/applied_efforts.csv", 3, 3);
  ASSERT_GT(rows.size(), end->seq() + 1) << out;
  const std::size_t off = first_torque_off(rows, static_cast<std::size_t>(end->seq()));
  ASSERT_LT(off, rows.size()) << out;
  const double at_off = speed(rows, off - 1, 1e-3, 3);
  EXPECT_LT(at_off, 0.02) << "torque went off while moving";
  for (std::size_t k = off; k < rows.size(); ++k) EXPECT_EQ(rows[k].mode, kTorqueOff) << k;
  std::printf(
      "[figure] Ctrl-C of launch: category 1 stop at cycle %llu, torque off at cycle %zu "
      "at %.4f m/s, %zu cycles recorded by the plant\n",
      static_cast<unsigned long long>(end->seq()), off, at_off, rows.size());
}

TEST(Supervisor, SigtermToTheSupervisorBringsTheRobotToRestBeforeTorqueOff) {
  the_cell_ends_at_rest("supervisor", 30);
}

TEST(Supervisor, SigtermToThePlantBringsTheRobotToRestBeforeTorqueOff) {
  the_cell_ends_at_rest("plant_server", 31);
}

}  // namespace
