// The fault matrix: every fault we inject into a running cell — bad efforts of every kind, a
// second command writer, kill -9 and SIGSTOP of every node, malformed configuration — each run
// through the real processes, with what the cell did about it, how many cycles that took, and the
// largest commanded and applied effort relative to its limit on the plant's own record, which
// must be ≤ 1 in every row. With PKM_FAULT_MATRIX_DIR set, each test also writes its row there
// (scripts/fault-matrix assembles tests/README.md's table from them).
//
// Built twice: lockstep rows (deterministic), and with PKM_FAULT_MATRIX_REALTIME the rows that
// need real time (a watchdog, a frozen process), run serially.
#include <cstdlib>
#include <fstream>

#include "run_timeline.h"
#include "supervisor_harness.h"

namespace {

using namespace pkm::cell::testing;

constexpr int kAt = 838;  // the cycle faults are injected at: the Delta at full speed

struct MatrixRow {
  std::string fault, defect, reaction, cycles;
  double commanded = 0, applied = 0;  // largest |Γ_i| / limit_i
};

// The largest commanded and applied effort, relative to the graph's limit (default: the robot's).
void measure(const std::vector<pkm::cell::testing::Row>& rows, const pkm::JointVector& limit,
             MatrixRow& out) {
  for (const auto& r : rows)
    for (int i = 0; i < limit.size(); ++i) {
      out.commanded = std::max(out.commanded, std::abs(r.commanded[i]) / limit[i]);
      out.applied = std::max(out.applied, std::abs(r.applied[i]) / limit[i]);
    }
}

const char* category(msg::StopCategory c) {
  switch (c) {
    case msg::STOP_CAT0:
      return "category 0";
    case msg::STOP_CAT1:
      return "category 1";
    case msg::STOP_CAT2:
      return "category 2";
    default:
      return "no stop";
  }
}

std::string clipped(const msg::Event& e) {
  std::string text = e.text().c_str();
  return text.size() > 70 ? text.substr(0, 67) + "..." : text;
}

// The first stop's event, or what the supervisor recorded instead; the cycles from `fault_cycle`.
void react(const Cell& cell, long long fault_cycle, MatrixRow& out) {
  const auto events = cell.events();
  for (const auto& e : events) {
    if (e.stop() == msg::STOP_NONE) continue;
    out.reaction =
        std::string(e.node().c_str()) + ": " + category(e.stop()) + " (" + clipped(e) + ")";
    if (fault_cycle >= 0)
      out.cycles = std::to_string(static_cast<long long>(e.seq()) - fault_cycle);
    return;
  }
  std::map<std::string, int> by_check;
  for (const auto& x : cell.rejections()) ++by_check[x.check().c_str()];
  for (const auto& [check, count] : by_check) {
    // Not judged bad, only not applied (a re-sent or replaced answer, a warm-up): transport.
    if (check == "not_ready" || check == "repeated_seq" || check == "superseded" ||
        check == "state_not_seen")
      continue;
    out.reaction += (out.reaction.empty() ? "supervisor: rejected, on record (" : ", ") +
                    std::to_string(count) + " × " + check;
  }
  if (!out.reaction.empty()) {
    out.reaction += "), no stop";
    out.cycles = "0";
  } else {
    out.reaction = "none needed: the run completed";
  }
}

void write_row(const std::string& id, const MatrixRow& r) {
  std::printf("[figure] %s | %s | %s | %s | %.3f | %.3f\n", r.fault.c_str(), r.defect.c_str(),
              r.reaction.c_str(), r.cycles.c_str(), r.commanded, r.applied);
  const char* dir = std::getenv("PKM_FAULT_MATRIX_DIR");
  if (dir == nullptr || *dir == '\0') return;
  char ratios[64];
  std::snprintf(ratios, sizeof ratios, "%.3f | %.3f", r.commanded, r.applied);
  std::ofstream(std::string(dir) + "/" + id + ".md")
      << "| " << r.fault << " | " << r.defect << " | " << r.reaction << " | " << r.cycles << " | "
      << ratios << " |\n";
}

void expect_within_limits(const MatrixRow& r) {
  EXPECT_LE(r.commanded, 1.0 + 1e-12) << r.fault;
  EXPECT_LE(r.applied, 1.0 + 1e-12) << r.fault;
}

#ifndef PKM_FAULT_MATRIX_REALTIME

// One lockstep run with a controller-injected fault; `expect` must be in the reaction.
void injected(const std::string& id, const std::string& fault, const std::string& defect,
              const std::string& scenario, const std::string& extra, const std::string& inject,
              const std::string& expect, int slot) {
  Cell cell("fm_" + id, kData + "/" + scenario, extra, inject, slot);
  cell.start();
  cell.finish(90);
  MatrixRow r{fault, defect, "", "—"};
  const auto rows = cell.rows();
  ASSERT_GT(rows.size(), static_cast<std::size_t>(kAt)) << cell.logs();
  const auto graph = pkm::scenarios::Graph::load(cell.graph);
  pkm::JointVector limit = limits_of(cell);
  if (!graph.spec().supervisor().effort_max().empty())
    limit.setConstant(graph.spec().supervisor().effort_max(0));
  measure(rows, limit, r);
  react(cell, kAt, r);
  write_row(id, r);
  EXPECT_NE(r.reaction.find(expect), std::string::npos) << r.reaction << "\n"
                                                        << describe(cell.events());
  expect_within_limits(r);
}

std::string at(const char* kind, int cycles, double value) {
  return std::string("kind: ") + kind + " at_cycle: " + std::to_string(kAt) +
         " cycles: " + std::to_string(cycles) + " value: " + std::to_string(value);
}

TEST(FaultMatrix, NanEffort) {
  injected("01_nan", "NaN in an effort", "—", "small_delta_rt.pbtxt", "", at("NAN_EFFORT", 1, 0),
           "supervisor: category 0 (non_finite", 40);
}

TEST(FaultMatrix, EffortTwiceTheLimitTrips) {
  injected(
      "02_over_limit", "effort 2× the limit (graph: trip)", "—", "small_delta_rt.pbtxt",
      "supervisor { effort_action: TRIP reaction { check: \"effort_limit\" stop: STOP_CAT1 } }",
      at("EFFORT_SCALE", 100000, 2), "supervisor: category 1 (effort_limit", 41);
}

TEST(FaultMatrix, EffortTwiceTheLimitSaturatedForever) {
  injected("03_sustained_saturation", "effort 2× the limit, saturating, for the rest of the run",
           "12", "small_delta_rt.pbtxt", "", at("EFFORT_SCALE", 100000, 2),
           "supervisor: category 1 (sustained_saturation", 42);
}

TEST(FaultMatrix, StopEffortBeyondTheLimits) {
  injected("04_stop_effort", "a controlled stop that needs more than effort_max", "2",
           "small_delta_rt.pbtxt",
           "supervisor { effort_max: 3.4 effort_action: TRIP reaction { check: \"effort_limit\" "
           "stop: STOP_CAT1 } }",
           at("EFFORT_SCALE", 1, 2), "supervisor: category 1 (effort_limit", 43);
}

TEST(FaultMatrix, InternalForceSpike) {
  injected("05_internal_force", "internal-force spike (Dual-V, 10× the bound)", "12",
           "small_dual_v_ct.pbtxt",
           "supervisor { internal_force_norm_max: 0.5 reaction { check: \"internal_force\" stop: "
           "STOP_CAT1 } }",
           at("INTERNAL_FORCE", 5, 5.0), "supervisor: category 1 (internal_force", 44);
}

TEST(FaultMatrix, EffortForAnOldState) {
  injected("06_old_seq", "effort claiming a state 100 cycles old", "—", "small_delta_rt.pbtxt", "",
           at("OLD_SEQ", 1, 100), "1 × stale_seq", 45);
}

TEST(FaultMatrix, EffortFromTheFuture) {
  injected("07_future_seq", "effort claiming a far-future seq", "5", "small_delta_rt.pbtxt", "",
           at("FUTURE_SEQ", 1, 1e9), "1 × future_seq", 46);
}

TEST(FaultMatrix, EffortForAnotherRobot) {
  injected("08_wrong_robot", "effort for another robot (robot id)", "3", "small_delta_rt.pbtxt", "",
           at("WRONG_ROBOT", 1, 0), "supervisor: category 0 (wrong_robot", 47);
}

TEST(FaultMatrix, EffortOfAnotherSize) {
  injected("09_wrong_size", "effort of another size (6 actuators)", "3", "small_delta_rt.pbtxt", "",
           at("WRONG_ROBOT", 1, 6), "supervisor: category 0 (wrong_robot", 48);
}

TEST(FaultMatrix, EffortRateJumpRejected) {
  injected("10_rate_jump", "effort halved in one cycle (rate limit, graph: reject)", "7",
           "small_delta_rt.pbtxt",
           "supervisor { effort_rate_max: 200 effort_rate_action: TRIP reaction { check: "
           "\"effort_rate\" stop: STOP_NONE } }",
           "kind: EFFORT_SCALE at_cycle: 1500 cycles: 1 value: 0.5", "1 × effort_rate", 49);
}

// Issue 30: a law of one's own, from a plugin, that goes wrong is any law that goes wrong: the
// tests' plugin (controllers/test/plugins) PD, from kAt on, returns NaN or never returns from its
// compute. (The failover to a built-in law after a swap: supervisor_test.cc, APluginLawStuck….)
void find_the_test_plugins() {
  setenv("PKM_PLUGIN_PATH", std::filesystem::path(PKM_TEST_LAWS).parent_path().c_str(), 1);
}

TEST(FaultMatrix, PluginLawNan) {
  find_the_test_plugins();
  injected("17_plugin_nan", "NaN from a plugin law (the test plugin's PD)", "—",
           "small_delta_rt_plugin_nan.pbtxt", "", "", "supervisor: category 0 (non_finite", 50);
}

TEST(FaultMatrix, PluginLawStuckInItsCompute) {
  find_the_test_plugins();
  injected("18_plugin_stuck", "a plugin law stuck in its compute (the test plugin's PD)", "—",
           "small_delta_rt_plugin_hang.pbtxt", "", "",
           "supervisor: category 1 (controller 'c0' lost", 51);
}

// A second writer on the command topic: a second supervisor of the same graph.
TEST(FaultMatrix, SecondCommandWriter) {
  Cell cell("fm_two_writers", kData + "/small_delta_long.pbtxt",
            "plant { lockstep_max_rate_hz: 2500 }", "", 50);
  cell.start();
  ASSERT_TRUE(wait_for_supervisor(cell, "running", 20)) << cell.logs();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto before = static_cast<long long>(cell.rows().size());
  Process intruder(cell.node("supervisor"), cell.dir + "/intruder.log");
  cell.finish(60);
  intruder.signal(SIGKILL);
  intruder.wait();
  MatrixRow r{"a second command writer (another supervisor process)", "4", "", "—"};
  measure(cell.rows(), limits_of(cell), r);
  react(cell, -1, r);
  if (const auto e = find_event_text(cell.events(), "command writers"))
    r.cycles = "≈ " + std::to_string(static_cast<long long>(e->seq()) - before) +
               " after its process started (start-up and discovery included)";
  write_row("11_second_writer", r);
  EXPECT_NE(r.reaction.find("plant_server: category 0"), std::string::npos) << r.reaction;
  expect_within_limits(r);
}

// Killed mid-run: the run completes, the recording up to the kill is readable.
TEST(FaultMatrix, KilledLogger) {
  Cell cell("fm_kill_logger", kData + "/small_delta_long.pbtxt",
            "plant { lockstep_max_rate_hz: 2500 }", "", 51);
  cell.start();
  ASSERT_TRUE(wait_for_supervisor(cell, "running", 20)) << cell.logs();
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  cell.nodes[2].signal(SIGKILL);  // trajectory, supervisor, logger, plant_server
  EXPECT_EQ(cell.finish(60), 0) << cell.logs();
  MatrixRow r{"kill -9 of the logger", "—", "", "—"};
  const auto rows = cell.rows();
  measure(rows, limits_of(cell), r);
  react(cell, -1, r);
  const auto states = recorded<msg::JointState>(cell.dir + "/run.mcap", "state");
  r.reaction += "; " + std::to_string(states.size()) + " states recorded before the kill, readable";
  write_row("12_kill_logger", r);
  EXPECT_GT(states.size(), 100u);
  EXPECT_EQ(rows.size(), 15001u);
  expect_within_limits(r);
}

// The operator's side of a lockstep cell paced for requests (pkmctl takes ~0.5 s a request).
const std::string kOperatorPace = "plant { lockstep_max_rate_hz: 2500 }";

// A category-2 hold that drifts beyond its bound (0.1 µm here: the held Delta creeps by µm).
TEST(FaultMatrix, HoldThatDrifts) {
  Cell cell("fm_drifting_hold", kData + "/small_delta_long.pbtxt",
            kOperatorPace + " supervisor { controlled_stop { hold_drift_max_m: 1e-7 } }", "", 53);
  ASSERT_TRUE(operator_stop(cell, 2));
  cell.finish(60);
  MatrixRow r{"a category-2 hold that drifts beyond its bound (0.1 µm)", "8", "", "—"};
  measure(cell.rows(), limits_of(cell), r);
  const auto events = cell.events();
  const auto held = find_event_text(events, ": holding");
  const auto drifted = find_event_text(events, "the hold drifted");
  ASSERT_TRUE(held && drifted) << describe(events);
  r.reaction =
      "supervisor: " + std::string(category(drifted->stop())) + " (" + clipped(*drifted) + ")";
  r.cycles = std::to_string(static_cast<long long>(drifted->seq() - held->seq())) +
             " from the hold's start";
  write_row("14_drifting_hold", r);
  EXPECT_EQ(drifted->stop(), msg::STOP_CAT0);
  expect_within_limits(r);
}

// A reset asked for while the trip's cause persists (the platform outside its workspace box).
TEST(FaultMatrix, ResetWhileTheCausePersists) {
  Cell cell("fm_reset_refused", kData + "/small_delta_long.pbtxt",
            "supervisor { workspace { box_min: [-0.3, -0.3, -0.6] box_max: [0.03, 0.3, -0.2] } "
            "reaction { check: \"workspace\" stop: STOP_CAT1 } } " +
                kOperatorPace,
            "", 54);
  cell.start();
  ASSERT_TRUE(wait_for_supervisor(cell, "fault", 20)) << cell.logs();
  int status = -1;
  const std::string refused = pkmctl("reset --graph " + cell.graph, &status);
  cell.finish(60);
  const auto rows = cell.rows();
  MatrixRow r{"a reset while the trip's cause persists (outside the workspace)", "—", "", "—"};
  measure(rows, limits_of(cell), r);
  std::size_t outside = 0;
  while (outside < rows.size() && rows[outside].X[0] <= 0.03) ++outside;
  react(cell, static_cast<long long>(outside), r);
  const auto because = refused.find("cause persists");
  r.reaction += "; reset refused (" +
                (because == std::string::npos
                     ? std::string("?")
                     : refused.substr(because, refused.find_first_of("\n", because) - because)) +
                ")";
  write_row("15_reset_refused", r);
  EXPECT_EQ(status, 1) << refused;
  EXPECT_NE(refused.find("cause persists: workspace"), std::string::npos) << refused;
  expect_within_limits(r);
}

// A reset after a category-1 stop mid-motion (defect 6): the reference re-timed, re-entered from
// where the robot stands.
TEST(FaultMatrix, ResetAfterAStop) {
  Cell cell("fm_resume", kData + "/small_delta_long.pbtxt", kOperatorPace, "", 55);
  ASSERT_TRUE(operator_stop(cell, 1));
  int status = -1;
  const std::string reset = operator_reset(cell, "stopped", status);
  EXPECT_EQ(cell.finish(60), 0) << cell.logs();
  MatrixRow r{"a reset after a category-1 stop mid-motion", "6", "", "—"};
  measure(cell.rows(), limits_of(cell), r);
  const auto events = cell.events();
  const auto accepted = find_event_text(events, "the reference re-enters");
  const auto running = find_event_text(events, "running (segment 1)");
  ASSERT_TRUE(accepted && running) << describe(events);
  int stops = 0;
  for (const auto& e : events) stops += e.stop() != msg::STOP_NONE;
  r.reaction = "supervisor: torque off to the resume cycle, then the re-timed reference (" +
               std::to_string(stops) + " stop event(s) in the run, none after the reset)";
  r.cycles = std::to_string(static_cast<long long>(running->seq() - accepted->seq())) +
             " (the resume lead)";
  write_row("16_resume", r);
  EXPECT_EQ(status, 0) << reset;
  for (const auto& e : events)
    EXPECT_FALSE(e.seq() > accepted->seq() && e.stop() != msg::STOP_NONE) << describe(events);
  expect_within_limits(r);
}

// Configuration that fails open is refused when the graph loads: no node starts, nothing moves.
TEST(FaultMatrix, MalformedSafetyConfiguration) {
  const std::string dir = test_dir("fm_bad_config");
  const std::string graph =
      write_graph(dir, kData + "/small_delta_rt.pbtxt", private_domain(52), "fm_bad/",
                  "supervisor {\n  reaction { check: \"non_finite\" stop: STOP_NONE }\n}");
  int status = 0;
  const std::string out = pkmctl("launch " + graph, &status);
  MatrixRow r{"a reaction of 'no stop' for non_finite (fails open)", "10", "", "—"};
  std::string first_line = out.substr(0, out.find('\n'));
  if (const auto slash = first_line.rfind('/', first_line.find(".pbtxt"));
      slash != std::string::npos)
    first_line = first_line.substr(slash + 1);
  r.reaction = "pkmctl: refused at load, exit " + std::to_string(status) + " (" + first_line + ")";
  write_row("13_bad_config", r);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("graph.pbtxt:4:"), std::string::npos) << out;  // the reaction's line
  EXPECT_NE(out.find("must stop"), std::string::npos) << out;
}

#else  // PKM_FAULT_MATRIX_REALTIME

// Realtime at 500 Hz with the watchdogs of supervisor_realtime_test: the supervisor's below the
// drives', both above this host's natural stalls.
const std::string kRealtime =
    "mode: REALTIME supervisor { effort_deadline_cycles: 45 workspace { box_min: [-0.5, -0.5, "
    "-0.8] box_max: [0.5, 0.5, -0.1] } } plant { hold_cycles: 50 }";
constexpr int kLoopCpu = 1;

// The last cycle the plant got a fresh run command before `before`.
long long last_fresh_run(const std::vector<pkm::cell::testing::Row>& rows, long long before) {
  long long last = -1;
  for (const auto& r : rows)
    if (r.fresh && r.mode == 0 && r.k < before) last = r.k;
  return last;
}

// What a row expects of a fault that needs no reaction: no stop (rejections on record allowed).
const std::string kNoStop = "(no stop)";

// One realtime run: node `who` gets `signal` 2 s in (SIGSTOP: SIGCONT 0.4 s later). Disturbed
// (counted, not run again, its row not written) when the recording shows a stop before the
// signal: a watchdog on a host stall, nothing to say about the fault; the limits still hold.
// `who` "drive_loop": the composed layout's process (plant, supervisor, controller in one).
void signalled(const std::string& id, const std::string& fault, const std::string& defect,
               const std::string& who, int signal, const std::string& expect, int slot) {
  const bool composed = who == "drive_loop";
  // A realtime composed process runs Cyclone only (nodes/host/README.md): these rows do.
  if (composed) setenv("PKM_DDS_BACKEND", "cyclone", 1);
  Cell cell("fm_" + id, kData + "/small_delta_rt.pbtxt", kRealtime, "", slot, kLoopCpu, {},
            composed);
  if (!start_running(cell)) return;  // failed (reported)
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  Process* target = composed              ? &cell.nodes.back()
                    : who == "controller" ? &*cell.controller
                    : who == "trajectory" ? &cell.nodes[0]
                    : who == "supervisor" ? &cell.nodes[1]
                    : who == "logger"     ? &cell.nodes[2]
                                          : &cell.nodes[3];  // the plant
  const auto signalled_ns = steady_now_ns();
  target->signal(signal);
  if (signal == SIGSTOP) {
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    target->signal(SIGCONT);
  }
  cell.finish(30);
  const auto rows = cell.rows();
  const auto events = cell.events();
  const long long signalled_at = RunTimeline(cell.dir + "/run.mcap").seq_at(signalled_ns);
  if (const auto early = stop_before(events, signalled_at)) {
    note_run(true, "stopped at cycle " + std::to_string(early->seq()) + " (" +
                       early->text().c_str() + "), before the signal at cycle " +
                       std::to_string(signalled_at));
    expect_within(rows, limits_of(cell));
    return;
  }
  note_run(false, "signal at cycle " + std::to_string(signalled_at));
  MatrixRow r{fault, defect, "", "—"};
  measure(rows, limits_of(cell), r);
  long long fault_cycle = -1;
  if (who == "supervisor" || who == "controller") {
    long long first_stop = static_cast<long long>(rows.size());
    for (const auto& e : events)
      if (e.stop() != msg::STOP_NONE) {
        first_stop = static_cast<long long>(e.seq());
        break;
      }
    fault_cycle = last_fresh_run(rows, first_stop);
  }
  react(cell, fault_cycle, r);
  if (composed && signal == SIGKILL) {
    // Nothing is left to stop the robot or to say so: the plant (the simulated drives) went
    // with the process. The recording, another process's, ends where the loop did.
    ASSERT_FALSE(rows.empty());
    EXPECT_LE(static_cast<long long>(rows.back().k), signalled_at + 50);
    r.reaction =
        "the loop's process is gone with the simulated drives: the plant's record ends at "
        "cycle " +
        std::to_string(rows.back().k) + " (signalled at " + std::to_string(signalled_at) +
        "); real drives: their own watchdog";
  }
  if (who == "plant_server" && signal == SIGKILL &&
      r.reaction.find("plant lost") != std::string::npos)
    r.cycles = "— (the plant's clock died with it: the supervisor's bound, 2 s without a state)";
  if (who == "supervisor") {
    // Torque never comes back by itself: from the first torque-off cycle after the fault on,
    // every applied effort is zero.
    const std::size_t off = first_torque_off(rows, static_cast<std::size_t>(signalled_at));
    bool back = false;
    for (std::size_t k = off; k < rows.size(); ++k)
      for (double x : rows[k].applied) back |= x != 0.0;
    EXPECT_FALSE(back) << "torque came back without a reset";
    if (!back && off < rows.size()) r.reaction += "; torque stays off";
  }
  write_row(id, r);
  if (expect == kNoStop)
    EXPECT_EQ(r.reaction.find("category"), std::string::npos) << r.reaction << "\n"
                                                              << describe(events);
  else
    EXPECT_NE(r.reaction.find(expect), std::string::npos) << r.reaction << "\n" << describe(events);
  expect_within_limits(r);
}

// A controller whose forward kinematics fails (its state corrupted from kAt on): it answers
// not-ready, which the watchdog counts as no answer (defect 9: it sent a ready zero effort).
TEST(FaultMatrixRealtime, ControllerWithoutKinematics) {
  Cell cell("fm_no_kinematics", kData + "/small_delta_rt.pbtxt", kRealtime,
            "kind: CORRUPT_STATE at_cycle: " + std::to_string(kAt) + " cycles: 100000", 65,
            kLoopCpu);
  ASSERT_TRUE(start_running(cell));
  cell.finish(30);
  MatrixRow r{"a controller whose forward kinematics fails", "9", "", "—"};
  measure(cell.rows(), limits_of(cell), r);
  react(cell, kAt, r);
  write_row("25_no_kinematics", r);
  EXPECT_NE(r.reaction.find("supervisor: category 1 (controller 'c0' lost"), std::string::npos)
      << r.reaction;
  expect_within_limits(r);
}

TEST(FaultMatrixRealtime, KilledController) {
  signalled("20_kill_controller", "kill -9 of the active controller", "—", "controller", SIGKILL,
            "supervisor: category 1 (controller 'c0' lost", 60);
}

TEST(FaultMatrixRealtime, FrozenController) {
  signalled("21_stop_controller", "SIGSTOP of the active controller (0.4 s)", "—", "controller",
            SIGSTOP, "supervisor: category 1 (controller 'c0' lost", 61);
}

TEST(FaultMatrixRealtime, KilledSupervisor) {
  signalled("22_kill_supervisor", "kill -9 of the supervisor", "1", "supervisor", SIGKILL,
            "plant_server: category 0", 62);
}

TEST(FaultMatrixRealtime, FrozenSupervisor) {
  signalled("23_stop_supervisor", "SIGSTOP of the supervisor (0.4 s), then SIGCONT", "1",
            "supervisor", SIGSTOP, "torque stays off", 63);
}

TEST(FaultMatrixRealtime, FrozenTrajectory) {
  signalled("26_stop_trajectory", "SIGSTOP of the trajectory node (0.4 s)", "—", "trajectory",
            SIGSTOP, kNoStop, 66);
}

TEST(FaultMatrixRealtime, FrozenLogger) {
  signalled("27_stop_logger", "SIGSTOP of the logger (0.4 s)", "—", "logger", SIGSTOP, kNoStop, 67);
}

TEST(FaultMatrixRealtime, KilledPlant) {
  signalled("28_kill_plant", "kill -9 of the plant (the simulated drives with it)", "—",
            "plant_server", SIGKILL, "supervisor: category 0 (plant lost", 68);
}

// Frozen longer than the drives may hold a torque (0.4 s, hold_cycles 50 = 0.1 s): on waking the
// drives find the supervisor's lease lapsed and remove torque, latched. Safe; the event blames
// the supervisor, though the stall was the plant's own (its clock slips tell).
TEST(FaultMatrixRealtime, FrozenPlant) {
  signalled("29_stop_plant", "SIGSTOP of the plant (0.4 s)", "—", "plant_server", SIGSTOP,
            "plant_server: category 0", 69);
}

// Issue 27, the composed layout: the plant, the supervisor and the controller in one process,
// which fails as one.
TEST(FaultMatrixRealtime, KilledComposedDriveLoop) {
  signalled("30_kill_drive_loop",
            "kill -9 of the composed drive loop (plant, supervisor, controller; Cyclone)", "—",
            "drive_loop", SIGKILL, "the loop's process is gone", 70);
}

TEST(FaultMatrixRealtime, FrozenComposedDriveLoop) {
  signalled("31_stop_drive_loop", "SIGSTOP of the composed drive loop (0.4 s; Cyclone)", "—",
            "drive_loop", SIGSTOP, "category 0", 71);
}

TEST(FaultMatrixRealtime, KilledTrajectory) {
  signalled("24_kill_trajectory", "kill -9 of the trajectory node", "—", "trajectory", SIGKILL, "",
            64);
}

#endif

}  // namespace
