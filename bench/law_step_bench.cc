// Cost of one control sample on the host, per robot: every registered law's Controller::step()
// alone, the host-side work each sample needs besides the law (forward kinematics of the measured
// joints, warm-started; the joint reference from the Cartesian sample), and a baseline (the
// closed-form inverse geometry) measured in the same run so that figures can be compared across
// machines as ratios. Targets (issue): step ≤ 5 µs on ARROW, ≤ 2 µs on Delta.
//
// Benchmarks: baseline/<robot>/inverse_geometry, host/<robot>/{trajectory_sample,
// forward_kinematics, joint_reference}, step/<robot>/<law>. A summary table (medians, ratio to
// the baseline, PASS/MISS) is printed after the run.
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench_gains.h"
#include "bench_support.h"
#include "pkm/controllers/registry.h"
#include "pkm/references/joint_reference.h"
#include "pkm/robots/catalogue.h"
#include "pkm/trajectory/builtin.h"

namespace pkm::bench {
namespace {

using robots::GeometryStatus;

/// Targets of the issue for step(), per robot (ns); robots without one are reported only.
const std::map<std::string, double> kStepTargetNs = {{"arrow", 5000.0}, {"delta", 2000.0}};

/// Everything a robot's benchmarks read, prepared once outside every timed loop.
struct RobotCase {
  explicit RobotCase(std::string_view robot_name)
      : name(robot_name),
        robot(robots::make_robot(robot_name)),
        trajectory(trajectory::make_builtin(thesis_trajectory(robot_name))),
        dt(1.0 / robot.description().control_rate_hz) {
    // A representative moving instant: the fastest sample of the thesis trajectory (10 ms grid).
    double best_speed = -1.0;
    for (double t = 0.0; t <= trajectory->duration_s(); t += 0.01) {
      const double speed = trajectory->sample(t).velocity.head<3>().norm();
      if (speed > best_speed) best_speed = speed, time_s = t;
    }
    sample = trajectory->sample(time_s);
    check(references::joint_reference(robot, sample, ref, desired), "joint reference");

    // Measured joints slightly off the reference: 1 mrad (rotary) or 0.1 mm (linear), a
    // different amount per joint, and a joint-rate error to match. Two mirror states (±) that
    // the step benchmarks alternate, so that integrators (RISE's sign integral) and estimates
    // stay bounded over millions of calls instead of drifting one way.
    const int n = robot.num_actuators();
    JointVector offset(n);
    for (int i = 0; i < n; ++i) {
      const bool rotary = robot.description().chains[i].kind == robots::ActuatorKind::kRotary;
      offset[i] = (rotary ? 1e-3 : 1e-4) * (1.0 + 0.25 * i) * (i % 2 == 0 ? 1.0 : -1.0);
    }
    for (int s = 0; s < 2; ++s) {
      const double sign = s == 0 ? 1.0 : -1.0;
      q[s] = ref.q + sign * offset;
      q_dot[s] = ref.q_dot + sign * 10.0 * offset;
      check(robot.try_kinematics_from_joints(q[s], q_dot[s], ref.X, measured[s]),
            "forward kinematics of the measured joints");
    }

    // Forward kinematics warm-started as the host does it: from the pose measured one sample
    // earlier.
    references::JointReference previous;
    robots::Kinematics previous_desired, previous_measured;
    check(references::joint_reference(robot, trajectory->sample(time_s - dt), previous,
                                      previous_desired),
          "previous joint reference");
    const JointVector q_previous = previous.q + offset;
    check(robot.try_kinematics_from_joints(q_previous, previous.q_dot + 10.0 * offset, previous.X,
                                           previous_measured),
          "previous forward kinematics");
    fk_guess = previous_measured.X;
  }

  void check(GeometryStatus s, const char* what) const {
    if (s != GeometryStatus::kOk)
      throw std::runtime_error(name + ": " + what + " at t = " + std::to_string(time_s) +
                               " s: " + std::string(robots::to_string(s)));
  }

  controllers::ControlInput input(int s) const {
    return {time_s, &q[s], &q_dot[s], &measured[s], &ref, &desired};
  }

  std::string name;
  robots::ParallelRobot robot;
  std::unique_ptr<trajectory::Trajectory> trajectory;
  double dt;
  double time_s = 0.0;
  trajectory::CartesianSample sample;
  references::JointReference ref;
  robots::Kinematics desired;
  std::array<JointVector, 2> q, q_dot;
  std::array<robots::Kinematics, 2> measured;
  PoseVector fk_guess;
};

void bench_inverse_geometry(benchmark::State& state, const RobotCase* c) {
  JointVector q;
  GeometryStatus s = GeometryStatus::kOk;
  for (auto _ : state) {
    s = c->robot.try_inverse_geometry(c->ref.X, q);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(q.data());
    benchmark::ClobberMemory();
  }
  if (s != GeometryStatus::kOk) state.SkipWithError("inverse geometry failed");
}

void bench_trajectory_sample(benchmark::State& state, const RobotCase* c) {
  double t = c->time_s;
  for (auto _ : state) {
    auto sample = c->trajectory->sample(t);
    benchmark::DoNotOptimize(sample);
    t = c->time_s + (t == c->time_s ? c->dt : 0.0);  // two nearby instants, as a stream would
  }
}

void bench_forward_kinematics(benchmark::State& state, const RobotCase* c) {
  robots::Kinematics k;
  GeometryStatus s = GeometryStatus::kOk;
  for (auto _ : state) {
    s = c->robot.try_kinematics_from_joints(c->q[0], c->q_dot[0], c->fk_guess, k);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(k);
    benchmark::ClobberMemory();
  }
  if (s != GeometryStatus::kOk) state.SkipWithError("forward kinematics failed");
}

void bench_joint_reference(benchmark::State& state, const RobotCase* c) {
  references::JointReference out;
  robots::Kinematics k;
  GeometryStatus s = GeometryStatus::kOk;
  for (auto _ : state) {
    s = references::joint_reference(c->robot, c->sample, out, k);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(out);
    benchmark::DoNotOptimize(k);
    benchmark::ClobberMemory();
  }
  if (s != GeometryStatus::kOk) state.SkipWithError("joint reference failed");
}

void bench_step(benchmark::State& state, const RobotCase* c, std::string law) {
  std::unique_ptr<controllers::Controller> controller;
  try {
    controller = controllers::make_controller(law, c->robot, gains(c->name, law));
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    for (auto _ : state) {
    }
    return;
  }
  std::array<controllers::ControlInput, 2> in = {c->input(0), c->input(1)};
  JointVector effort;
  double t = 0.0;
  int which = 0;
  long invalid = 0;
  // Off the initial transient (RISE's Γ(t0) = 0, the hand-over offset) before timing.
  for (int i = 0; i < 200; ++i, t += c->dt, which ^= 1) {
    in[which].time_s = t;
    invalid += controller->step(in[which], c->dt, effort) != controllers::StepResult::kOk;
  }
  for (auto _ : state) {
    in[which].time_s = t;
    const auto r = controller->step(in[which], c->dt, effort);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(effort.data());
    benchmark::ClobberMemory();
    invalid += r != controllers::StepResult::kOk;
    t += c->dt;
    which ^= 1;
  }
  if (invalid != 0)
    state.SkipWithError(("step() rejected " + std::to_string(invalid) + " inputs").c_str());
  else if (!effort.allFinite())
    state.SkipWithError("effort is not finite after the run");
}

void print_summary(const MedianCollector& collector, const std::vector<std::string>& robots,
                   const std::vector<std::string>& laws) {
  if (collector.figures().empty()) return;  // --benchmark_list_tests, or nothing matched
  TimeTable table(collector, "law_step_bench", "law");
  for (const auto& robot : robots) {
    const auto target = kStepTargetNs.find(robot);
    table.robot(robot, target == kStepTargetNs.end() ? 0.0 : target->second);
    table.row("[host: traj sample]", "host/" + robot + "/trajectory_sample", false);
    table.row("[host: FK warm]", "host/" + robot + "/forward_kinematics", false);
    table.row("[host: joint_ref]", "host/" + robot + "/joint_reference", false);
    for (const auto& law : laws) table.row(law, "step/" + robot + "/" + law, true);
  }
  table.targets("step <= 5000 ns on arrow, <= 2000 ns on delta");
}

}  // namespace
}  // namespace pkm::bench

int main(int argc, char** argv) {
  using namespace pkm;
  bench::Arguments args(argc, argv, bench::kPerCallDefaults);
  if (!bench::initialize(args)) return 1;

  std::vector<std::string> robot_names, law_names;
  for (auto r : robots::robot_names()) robot_names.emplace_back(r);
  for (auto l : controllers::law_names()) law_names.emplace_back(l);

  std::vector<std::unique_ptr<bench::RobotCase>> cases;
  for (const auto& robot : robot_names) {
    cases.push_back(std::make_unique<bench::RobotCase>(robot));
    const bench::RobotCase* c = cases.back().get();
    benchmark::RegisterBenchmark(("baseline/" + robot + "/inverse_geometry").c_str(),
                                 bench::bench_inverse_geometry, c);
    benchmark::RegisterBenchmark(("host/" + robot + "/trajectory_sample").c_str(),
                                 bench::bench_trajectory_sample, c);
    benchmark::RegisterBenchmark(("host/" + robot + "/forward_kinematics").c_str(),
                                 bench::bench_forward_kinematics, c);
    benchmark::RegisterBenchmark(("host/" + robot + "/joint_reference").c_str(),
                                 bench::bench_joint_reference, c);
    for (const auto& law : law_names)
      benchmark::RegisterBenchmark(("step/" + robot + "/" + law).c_str(), bench::bench_step, c,
                                   law);
  }

  bench::MedianCollector collector;
  benchmark::RunSpecifiedBenchmarks(&collector);
  bench::print_summary(collector, robot_names, law_names);
  benchmark::Shutdown();
  return 0;
}
