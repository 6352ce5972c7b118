// Throughput of the in-process closed loop (pkm::sim::ClosedLoop): control steps per second of
// wall time, each step being measure → reference → forward kinematics → law → saturation →
// metrics → one RK4 step of the plant at the control rate. One iteration is one whole run of the
// robot's thesis trajectory repeated to about 20 s, reported as items_per_second
// (= control steps/s). Target (issue): ≥ 200 000 control steps/s for Delta.
//
// Benchmarks: sim/<robot>/<law> for law ∈ {pd, adaptive_rise} on every robot (Delta
// delta_pick_and_place at 1 kHz, Dual-V D.1, VELOCE D.3, ARROW D.4, each at its robot's control
// rate), and part/<robot>/{plant_rk4_step, plant_kinematics_from_pose} (the plant's share of a
// step). A summary table is printed after the run.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench_gains.h"
#include "bench_support.h"
#include "pkm/controllers/registry.h"
#include "pkm/references/joint_reference.h"
#include "pkm/robots/catalogue.h"
#include "pkm/robots/plant_dynamics.h"
#include "pkm/sim/closed_loop.h"
#include "pkm/trajectory/builtin.h"
#include "pkm/trajectory/repeated.h"

namespace pkm::bench {
namespace {

constexpr double kDeltaTargetStepsPerSecond = 200000.0;
constexpr double kRunLengthS = 20.0;  // the thesis's runs last about 20–25 s (spec §5.1)
const std::vector<std::string> kLaws = {"pd", "adaptive_rise"};

/// The plant the closed-loop test drives: what the controllers' model lacks (link inertia,
/// viscous friction, a 20 % heavier plate).
robots::PlantDynamics make_plant(const robots::ParallelRobot& model) {
  ParameterVector truth = model.nominal_parameters();
  truth[model.description().platform_mass_parameter] *= 1.2;
  robots::PlantRealism realism;
  realism.link_inertia = true;
  realism.viscous_friction =
      JointVector::Constant(model.num_actuators(), model.name() == "arrow" ? 20.0 : 0.02);
  return robots::PlantDynamics(model, truth, realism);
}

/// The thesis trajectory repeated a whole number of times, as close to kRunLengthS as possible
/// (Delta 17 × 1.2 s, Dual-V 10 × 2.0 s, VELOCE 4 × 4.6 s, ARROW 1 × 18.5 s).
std::unique_ptr<trajectory::Trajectory> run_trajectory(std::string_view robot) {
  auto base = trajectory::make_builtin(thesis_trajectory(robot));
  const double period = base->duration_s();
  const double repetitions = std::max(1.0, std::round(kRunLengthS / period));
  return std::make_unique<trajectory::Repeated>(std::move(base), repetitions * period);
}

void bench_closed_loop(benchmark::State& state, std::string robot, std::string law) {
  const auto model = robots::make_robot(robot);
  const double rate_hz = model.description().control_rate_hz;
  const std::string trajectory_name(run_trajectory(robot)->name());
  std::int64_t steps = 0;
  sim::RunResult result;
  for (auto _ : state) {
    // A ClosedLoop runs once (it consumes its controller): a fresh one per iteration, built
    // outside the timing.
    state.PauseTiming();
    sim::ClosedLoop loop(make_plant(model),
                         controllers::make_controller(law, model, gains(robot, law)),
                         run_trajectory(robot), rate_hz);
    state.ResumeTiming();
    result = loop.run();
    steps += result.samples;
    if (result.plant_fault) {
      state.SkipWithError(("plant fault: " + result.fault).c_str());
      break;
    }
  }
  state.SetItemsProcessed(steps);
  state.SetLabel(trajectory_name + " @ " + std::to_string(static_cast<int>(rate_hz)) + " Hz");
  state.counters["steps_per_run"] = result.samples;
  // Simulated seconds per wall-clock second.
  state.counters["x_realtime"] =
      benchmark::Counter(static_cast<double>(steps) / rate_hz, benchmark::Counter::kIsRate);
  state.counters["rmse_mm"] = result.rmse_translation_mm;  // sanity: the loop really tracks
}

/// The state and effort of the plant at the fastest instant of the thesis trajectory, with the
/// model's inverse dynamics as the effort (what a good controller applies).
struct PlantCase {
  explicit PlantCase(std::string_view robot)
      : model(robots::make_robot(robot)), plant(make_plant(model)) {
    const auto trajectory = trajectory::make_builtin(thesis_trajectory(robot));
    double best = -1.0, t_best = 0.0;
    for (double t = 0.0; t <= trajectory->duration_s(); t += 0.01) {
      const double speed = trajectory->sample(t).velocity.head<3>().norm();
      if (speed > best) best = speed, t_best = t;
    }
    references::JointReference ref;
    robots::Kinematics k;
    if (references::joint_reference(model, trajectory->sample(t_best), ref, k) !=
        robots::GeometryStatus::kOk)
      throw std::runtime_error(std::string(robot) + ": joint reference failed");
    state = {ref.X, ref.X_dot};
    model.inverse_dynamics(k, ref.q_ddot, model.nominal_parameters(), effort);
    dt = 1.0 / model.description().control_rate_hz;
  }
  robots::ParallelRobot model;
  robots::PlantDynamics plant;
  robots::PlantState state;
  JointVector effort;
  double dt = 0.0;
};

void bench_plant_rk4(benchmark::State& state, const PlantCase* c) {
  robots::GeometryStatus s = robots::GeometryStatus::kOk;
  for (auto _ : state) {
    robots::PlantState x = c->state;
    s = c->plant.step(x, c->effort, c->dt);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(x);
    benchmark::ClobberMemory();
  }
  if (s != robots::GeometryStatus::kOk) state.SkipWithError("plant step failed");
}

void bench_plant_kinematics(benchmark::State& state, const PlantCase* c) {
  robots::Kinematics k;
  robots::GeometryStatus s = robots::GeometryStatus::kOk;
  for (auto _ : state) {
    s = c->plant.robot().try_kinematics_from_pose(c->state.X, c->state.X_dot, k);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(k);
    benchmark::ClobberMemory();
  }
  if (s != robots::GeometryStatus::kOk) state.SkipWithError("kinematics from pose failed");
}

double counter(const Figure& f, const char* name) {
  const auto it = f.counters.find(name);
  return it == f.counters.end() ? 0.0 : it->second;
}

void print_summary(const MedianCollector& collector, const std::vector<std::string>& robots) {
  if (collector.figures().empty()) return;
  std::FILE* out = collector.summary_stream();
  bool any_median = false;
  for (const auto& [name, f] : collector.figures()) any_median |= f.from_median;
  std::fprintf(out, "\nsim_bench summary (%s)\n",
               any_median ? "medians over repetitions" : "single run");
  std::fprintf(out, "%-8s %-15s %14s %10s %12s %12s  %s\n", "robot", "law", "steps/s", "ns/step",
               "x realtime", "target", "verdict");
  for (const auto& robot : robots)
    for (const auto& law : kLaws) {
      // UseRealTime() appends "/real_time" to the registered name.
      const std::string name = "sim/" + robot + "/" + law + "/real_time";
      const Figure* f = collector.find(name);
      if (f == nullptr) {
        if (const auto it = collector.figures().find(name); it != collector.figures().end())
          std::fprintf(out, "%-8s %-15s ERROR: %s\n", robot.c_str(), law.c_str(),
                       it->second.error_message.c_str());
        continue;
      }
      const double rate = counter(*f, "items_per_second");
      const bool judged = robot == "delta";
      char goal[16] = "-";
      if (judged) std::snprintf(goal, sizeof goal, ">= %.0f", kDeltaTargetStepsPerSecond);
      std::fprintf(out, "%-8s %-15s %14.0f %10.0f %12.1f %12s  %s\n", robot.c_str(), law.c_str(),
                   rate, rate > 0 ? 1e9 / rate : 0.0, counter(*f, "x_realtime"), goal,
                   judged ? (rate >= kDeltaTargetStepsPerSecond ? "PASS" : "MISS") : "");
    }
  std::fprintf(out, "plant share of a step (median ns):\n");
  for (const auto& robot : robots) {
    const Figure* rk4 = collector.find("part/" + robot + "/plant_rk4_step");
    const Figure* kin = collector.find("part/" + robot + "/plant_kinematics_from_pose");
    if (rk4 == nullptr && kin == nullptr) continue;
    std::fprintf(out, "%-8s RK4 step %8.0f   kinematics_from_pose %8.0f\n", robot.c_str(),
                 rk4 ? rk4->real_ns : 0.0, kin ? kin->real_ns : 0.0);
  }
}

}  // namespace
}  // namespace pkm::bench

int main(int argc, char** argv) {
  using namespace pkm;
  bench::Arguments args(argc, argv,
                        {"--benchmark_repetitions=5", "--benchmark_report_aggregates_only=true"});
  if (!bench::initialize(args)) return 1;

  std::vector<std::string> robot_names;
  for (auto r : robots::robot_names()) robot_names.emplace_back(r);
  std::vector<std::unique_ptr<bench::PlantCase>> plants;
  for (const auto& robot : robot_names) {
    for (const auto& law : bench::kLaws)
      benchmark::RegisterBenchmark(("sim/" + robot + "/" + law).c_str(), bench::bench_closed_loop,
                                   robot, law)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    plants.push_back(std::make_unique<bench::PlantCase>(robot));
    benchmark::RegisterBenchmark(("part/" + robot + "/plant_rk4_step").c_str(),
                                 bench::bench_plant_rk4, plants.back().get());
    benchmark::RegisterBenchmark(("part/" + robot + "/plant_kinematics_from_pose").c_str(),
                                 bench::bench_plant_kinematics, plants.back().get());
  }

  bench::MedianCollector collector;
  benchmark::RunSpecifiedBenchmarks(&collector);
  bench::print_summary(collector, robot_names);
  benchmark::Shutdown();
  return 0;
}
