// Cost of the safety supervisor's limit checks per control cycle on the host, per robot: one
// LimitChecker::check_state + check_effort, under three configurations, the two halves alone,
// and a baseline (the closed-form inverse geometry) measured in the same run so that figures can
// be compared across machines as ratios. Target (issue): a cycle ≤ 3 µs on ARROW.
//
// Benchmarks: baseline/<robot>/inverse_geometry, cycle/<robot>/{default_limits, all_checks,
// saturating}, part/<robot>/{check_state, check_effort}. A summary table (medians, ratio to the
// baseline, PASS/MISS) is printed after the run.
#include <array>
#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench_support.h"
#include "pkm/robots/catalogue.h"
#include "pkm/supervisor/limits.h"

namespace pkm::bench {
namespace {

using supervisor::CheckResult;
using supervisor::LimitChecker;
using supervisor::Limits;

/// Target of the issue for one cycle, per robot (ns); robots without one are reported only.
const std::map<std::string, double> kCycleTargetNs = {{"arrow", 3000.0}};

/// The checker configurations a cycle is timed under.
enum class Setup {
  kDefaultLimits,  ///< supervisor::default_limits: effort clamp, joint range, workspace box
  kAllChecks,      ///< every check on and passing: the common path with the most work
  kSaturating,     ///< all checks, one actuator at 1.5× its limit: clamp + internal re-check
};

/// Everything a robot's benchmarks read, prepared once outside every timed loop.
struct RobotCase {
  explicit RobotCase(std::string_view robot_name)
      : name(robot_name),
        robot(robots::make_robot(robot_name)),
        dt(1.0 / robot.description().control_rate_hz) {
    // A moving instant inside the verified workspace, off home on every axis the robot has, and
    // its mirror image: the benchmarks alternate the two, so the kinematics change every cycle
    // and the effort changes by a rate-limited step.
    const auto& d = robot.description();
    const int m = robot.num_dof();
    for (int s = 0; s < 2; ++s) {
      const double sign = s == 0 ? 1.0 : -1.0;
      X[s] = robot.pose_from_offset(sign * 0.4 * d.workspace_max);
      const PoseVector X_dot = PoseVector::Constant(m, 0.2 * sign);  // 0.2 m/s, 0.2 rad/s
      const robots::Kinematics k = robot.kinematics_from_pose(X[s], X_dot);
      q[s] = k.q;
      q_dot[s] = k.q_dot;
      // The model's effort there, projected as the controllers do on redundant robots [4.48].
      const JointVector q_ddot = k.Jm * PoseVector::Constant(m, 2.0) + k.Jm_dot * X_dot;
      JointVector model_effort;
      robot.inverse_dynamics(k, q_ddot, robot.nominal_parameters(), model_effort);
      JointMatrix R;
      robot.internal_force_projector(k, R);
      effort[s] = R * model_effort;
      // Actuator 0 at 1.5× its limit, along R e_0 so that the projection keeps it there.
      const double push = (1.5 * robot.effort_limits()[0] - effort[s][0]) / R(0, 0);
      over_limit[s] = effort[s] + push * R.col(0);
    }
    // The rate limit must let the alternation through: twice the largest change per sample.
    const JointVector change = (effort[0] - effort[1]).cwiseAbs();
    const JointVector effort_max = robot.effort_limits();
    rate_max = 2.0 * (change.array().max(0.01 * effort_max.array())) / dt;
  }

  Limits limits(Setup setup) const {
    Limits l = supervisor::default_limits(robot);
    if (setup == Setup::kDefaultLimits) return l;
    const int n = robot.num_actuators();
    l.effort_rate_max = rate_max;
    l.q_dot_max = JointVector::Constant(n, 50.0);  // rad/s or m/s, well above the motion's
    if (robot.is_redundant()) {
      l.project_internal_forces = true;
      // Loose enough that clamping one actuator (kSaturating) does not trip: the timing is of
      // the checks, and every output is verified.
      l.internal_force_norm_max = l.effort_max.norm();
      l.internal_force_component_max = l.effort_max.maxCoeff();
    }
    return l;
  }

  std::string name;
  robots::ParallelRobot robot;
  double dt;
  std::array<PoseVector, 2> X;
  std::array<JointVector, 2> q, q_dot, effort, over_limit;
  JointVector rate_max;
};

void bench_inverse_geometry(benchmark::State& state, const RobotCase* c) {
  JointVector q;
  robots::GeometryStatus s = robots::GeometryStatus::kOk;
  for (auto _ : state) {
    s = c->robot.try_inverse_geometry(c->X[0], q);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(q.data());
    benchmark::ClobberMemory();
  }
  if (s != robots::GeometryStatus::kOk) state.SkipWithError("inverse geometry failed");
}

/// Counts what the timed loop must not see: a tripped (or rejected) result.
struct Trips {
  long count = 0;
  std::string first;
  void note(const CheckResult& r) {
    if (!r.tripped) return;
    if (count++ == 0 && r.first_trip >= 0)
      first = std::string(supervisor::to_string(r.verdicts[r.first_trip].check));
  }
  void report(benchmark::State& state) const {
    if (count > 0)
      state.SkipWithError((std::to_string(count) + " tripped results, first " + first).c_str());
  }
};

void bench_cycle(benchmark::State& state, const RobotCase* c, Setup setup) {
  LimitChecker checker(c->robot, c->limits(setup), c->dt);
  const auto& efforts = setup == Setup::kSaturating ? c->over_limit : c->effort;
  JointVector out;
  std::uint64_t seq = 0;
  Trips trips;
  for (auto _ : state) {
    const int s = static_cast<int>(seq & 1);
    const CheckResult& rs = checker.check_state(seq, c->q[s], c->q_dot[s], c->X[s]);
    const CheckResult& re = checker.check_effort(seq, efforts[s], out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
    trips.note(rs);
    trips.note(re);
    ++seq;
  }
  trips.report(state);
}

void bench_check_state(benchmark::State& state, const RobotCase* c) {
  LimitChecker checker(c->robot, c->limits(Setup::kAllChecks), c->dt);
  std::uint64_t seq = 0;
  Trips trips;
  for (auto _ : state) {
    const int s = static_cast<int>(seq & 1);
    const CheckResult& r = checker.check_state(seq, c->q[s], c->q_dot[s], c->X[s]);
    benchmark::DoNotOptimize(&r);
    benchmark::ClobberMemory();
    trips.note(r);
    ++seq;
  }
  trips.report(state);
}

void bench_check_effort(benchmark::State& state, const RobotCase* c) {
  // One state, many efforts: the effort half alone (alternating, so the rate limit works).
  LimitChecker checker(c->robot, c->limits(Setup::kAllChecks), c->dt);
  Trips trips;
  trips.note(checker.check_state(1, c->q[0], c->q_dot[0], c->X[0]));
  JointVector out;
  int s = 0;
  for (auto _ : state) {
    const CheckResult& r = checker.check_effort(1, c->effort[s], out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
    trips.note(r);
    s ^= 1;
  }
  trips.report(state);
}

const char* setup_name(Setup s) {
  switch (s) {
    case Setup::kDefaultLimits:
      return "default_limits";
    case Setup::kAllChecks:
      return "all_checks";
    case Setup::kSaturating:
      return "saturating";
  }
  return "?";
}
constexpr std::array<Setup, 3> kSetups = {Setup::kDefaultLimits, Setup::kAllChecks,
                                          Setup::kSaturating};

void print_summary(const MedianCollector& collector, const std::vector<std::string>& robots) {
  if (collector.figures().empty()) return;  // --benchmark_list_tests, or nothing matched
  TimeTable table(collector, "supervisor_check_bench", "cycle");
  for (const auto& robot : robots) {
    const auto target = kCycleTargetNs.find(robot);
    table.robot(robot, target == kCycleTargetNs.end() ? 0.0 : target->second);
    table.row("[part: check_state]", "part/" + robot + "/check_state", false);
    table.row("[part: check_effort]", "part/" + robot + "/check_effort", false);
    for (const Setup s : kSetups)
      table.row(setup_name(s), "cycle/" + robot + "/" + setup_name(s), true);
  }
  table.targets("check_state + check_effort <= 3000 ns on arrow");
}

}  // namespace
}  // namespace pkm::bench

int main(int argc, char** argv) {
  using namespace pkm;
  bench::Arguments args(argc, argv, bench::kPerCallDefaults);
  if (!bench::initialize(args)) return 1;

  std::vector<std::string> robot_names;
  for (auto r : robots::robot_names()) robot_names.emplace_back(r);

  std::vector<std::unique_ptr<bench::RobotCase>> cases;
  for (const auto& robot : robot_names) {
    cases.push_back(std::make_unique<bench::RobotCase>(robot));
    const bench::RobotCase* c = cases.back().get();
    benchmark::RegisterBenchmark(("baseline/" + robot + "/inverse_geometry").c_str(),
                                 bench::bench_inverse_geometry, c);
    benchmark::RegisterBenchmark(("part/" + robot + "/check_state").c_str(),
                                 bench::bench_check_state, c);
    benchmark::RegisterBenchmark(("part/" + robot + "/check_effort").c_str(),
                                 bench::bench_check_effort, c);
    for (const bench::Setup s : bench::kSetups)
      benchmark::RegisterBenchmark(("cycle/" + robot + "/" + bench::setup_name(s)).c_str(),
                                   bench::bench_cycle, c, s);
  }

  bench::MedianCollector collector;
  benchmark::RunSpecifiedBenchmarks(&collector);
  bench::print_summary(collector, robot_names);
  benchmark::Shutdown();
  return 0;
}
