// PlantRun: the drives take what arrived, held commands are counted as missed, every cycle is
// recorded (the CSV plant_server --record writes, read back by the cell's tests and pkmctl) and
// scored, late setpoints or not, the same; the JSON result line is the one pkmctl parses.
#include "pkm/plant_server/plant_run.h"

#include <fstream>
#include <memory>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>

#include "pkm/robots/catalogue.h"

namespace pkm::plant_server {
namespace {

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> v;
  for (std::string line; std::getline(in, line);) v.push_back(line);
  return v;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> v;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) v.push_back(c);
  return v;
}

SimulatedDrives delta_drives(double dt) {
  const auto robot = robots::make_robot("delta");
  return SimulatedDrives(
      sim::PlantSide(robots::PlantDynamics(robot, robot.nominal_parameters(), {}), {}, {},
                     robot.home_pose(), dt),
      /*hold_cycles=*/10);
}

TEST(PlantRun, RecordsAndScoresEveryCycleAndCountsTheHeldOnes) {
  const auto robot = robots::make_robot("delta");
  const double dt = 1.0 / robot.description().control_rate_hz;
  auto drives = delta_drives(dt);
  const std::string path = ::testing::TempDir() + "/plant_run_test.csv";
  std::remove(path.c_str());
  {
    PlantRun run(drives, path);
    const JointVector effort = 0.01 * robot.effort_limits();
    trajectory::CartesianSample home;  // no offset: the start pose
    Encoders e;
    for (int k = 0; k < 6; ++k) {
      ASSERT_EQ(drives.read_encoders(k * dt, e), ReadStatus::kOk);
      PlantRun::Arrival a;
      a.answered = k != 2 && k != 3;
      a.latency_ns = 1000 + k;
      a.mode = 0;
      a.command = DriveCommand::torque(true, false, effort * (k + 1));
      (void)run.arrive(a);
      home.time_s = k * dt;
      run.apply(k);
      run.score(home);
    }
    EXPECT_EQ(run.missed_commands(), 2);
    LoopPacing pacing(true, dt, 0, steady_loop_clock());
    const auto totals = run.totals(false, pacing);
    EXPECT_EQ(totals.samples, 6);
    EXPECT_EQ(totals.missed_commands, 2);
    EXPECT_GT(totals.rmse_translation_mm, 0.0);  // it moved off its setpoint …
    EXPECT_LT(totals.rmse_translation_mm, 1.0);  // … a little, in 6 ms
    EXPECT_FALSE(totals.fault);
  }
  const auto lines = lines_of(path);
  ASSERT_EQ(lines.size(), 7u);
  EXPECT_EQ(lines[0],
            "k,fresh,latency_ns,mode,commanded0,commanded1,commanded2,applied0,applied1,applied2,"
            "X0,X1,X2");
  const auto row1 = split(lines[2]), held = split(lines[3]), back = split(lines[5]);
  ASSERT_EQ(row1.size(), 13u);
  EXPECT_EQ(row1[0], "1");
  EXPECT_EQ(row1[1], "1");
  EXPECT_EQ(row1[2], "1001");
  EXPECT_EQ(row1[3], "0");
  EXPECT_EQ(held[1], "0");   // not fresh
  EXPECT_EQ(held[2], "-1");  // no latency
  EXPECT_EQ(held[3], "-1");  // no mode
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(held[4 + i], row1[4 + i]) << "the held command is cycle 1's";
    EXPECT_EQ(std::stod(row1[4 + i]), std::stod(row1[7 + i])) << "within limits: as commanded";
  }
  EXPECT_EQ(back[1], "1");
  EXPECT_DOUBLE_EQ(std::stod(back[4]), 5 * 0.01 * robot.effort_limits()[0]);
  EXPECT_EQ(std::stod(split(lines[1])[10]), robot.home_pose()[0]);  // the true pose at cycle 0
  // Every number reads back to the very double recorded (the shortest exact form).
  const JointVector commanded = 0.01 * robot.effort_limits() * 5;  // as the loop computed it
  EXPECT_EQ(std::stod(back[4]), commanded[0]);
}

// A cycle waits for its setpoint without holding up the drives; scored late, in cycle order, the
// run's numbers are those of a run scored at once, to the last bit (lockstep runs are compared
// with in-process ones). A full window is the loop's cue to wait.
TEST(PlantRun, LateSetpointsAreScoredInOrderToTheSameNumbers) {
  const double dt = 0.001;
  auto at_once_drives = delta_drives(dt), late_drives = delta_drives(dt);
  PlantRun at_once(at_once_drives, ""), late(late_drives, "", /*scoring_window=*/8);
  std::vector<trajectory::CartesianSample> setpoints(40);
  for (int k = 0; k < 40; ++k) {
    setpoints[k].time_s = k * dt;
    setpoints[k].position = Xyza(0.001 * k, 0, -0.0005 * k, 0);  // moving away: errors grow
  }
  const JointVector effort = 0.02 * robots::make_robot("delta").effort_limits();
  Encoders e;
  int waits = 0;
  for (int k = 0; k < 40; ++k) {
    PlantRun::Arrival a;
    a.answered = true;
    a.command = DriveCommand::torque(true, false, effort);
    for (auto* r : {&at_once, &late}) {
      auto& d = r == &at_once ? at_once_drives : late_drives;
      ASSERT_EQ(d.read_encoders(k * dt, e), ReadStatus::kOk);
      (void)r->arrive(a);
      r->apply(k);
    }
    at_once.score(setpoints[k]);
    // The late run's setpoints arrive five cycles late, then stop for a while.
    const long long arrived = k < 20 ? k - 5 : k < 30 ? 14 : k;
    late.score_available([&](long long i) { return i <= arrived ? &setpoints[i] : nullptr; });
    if (late.must_wait_for_setpoints()) {
      ++waits;
      EXPECT_EQ(late.unscored(), 8);
      late.score_available([&](long long i) { return i <= k ? &setpoints[i] : nullptr; });
    }
  }
  EXPECT_GT(waits, 0);
  late.score_available([&](long long i) { return &setpoints[i]; });
  EXPECT_EQ(late.unscored(), 0);
  LoopPacing pacing(true, dt, 0, steady_loop_clock());
  const auto a = at_once.totals(false, pacing), b = late.totals(false, pacing);
  EXPECT_EQ(a.samples, 40);
  EXPECT_EQ(b.samples, 40);
  EXPECT_GT(a.rmse_translation_mm, 0.0);
  EXPECT_EQ(a.rmse_translation_mm, b.rmse_translation_mm);
  EXPECT_EQ(a.rmse_joint, b.rmse_joint);
  EXPECT_EQ(result_line(a), result_line(b));
}

// A trajectory that stops streaming (killed) costs the score its cycles, never the drives one:
// with the window full the oldest cycle goes unscored and the run goes on.
TEST(PlantRun, ATrajectoryThatStopsCostsTheScoreNotTheDrives) {
  const double dt = 0.001;
  auto drives = delta_drives(dt);
  PlantRun run(drives, "", /*scoring_window=*/8);
  const trajectory::CartesianSample setpoint{};
  const JointVector effort = 0.02 * robots::make_robot("delta").effort_limits();
  Encoders e;
  for (int k = 0; k < 40; ++k) {
    PlantRun::Arrival a;
    a.answered = true;
    a.command = DriveCommand::torque(true, false, effort);
    ASSERT_EQ(drives.read_encoders(k * dt, e), ReadStatus::kOk);
    (void)run.arrive(a);
    run.apply(k);
    if (k < 10) run.score_available([&](long long) { return &setpoint; });  // then none come
    while (run.must_wait_for_setpoints()) run.skip_oldest();
    ASSERT_LT(run.unscored(), 8);
  }
  LoopPacing pacing(true, dt, 0, steady_loop_clock());
  EXPECT_EQ(run.totals(false, pacing).samples, 10);
  EXPECT_EQ(run.skipped(), 40 - 10 - run.unscored());
}

// pkmctl and the cell's tests parse this line; the RMSEs keep every digit (lockstep runs are
// compared with in-process ones).
TEST(ResultLine, IsTheJsonPkmctlParses) {
  RunTotals t{2401, 0.1, 1.0 / 3, 2.5, 7, 3, 312.3456, false, {}};
  EXPECT_EQ(result_line(t),
            "{\"samples\": 2401, \"rmse_translation_mm\": 0.10000000000000001, "
            "\"rmse_rotation_deg\": 0.33333333333333331, \"rmse_joint\": 2.5, "
            "\"missed_commands\": 7, \"clock_slips\": 3, \"slipped_ms\": 312.346, "
            "\"fault\": false}\n");
  t.fault = true;
  EXPECT_NE(result_line(t).find("\"fault\": true}"), std::string::npos);
}

}  // namespace
}  // namespace pkm::plant_server
