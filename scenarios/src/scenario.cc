#include "pkm/scenarios/scenario.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <google/protobuf/text_format.h>

#include "pkm/config/text_proto.h"
#include "pkm/controllers/plugin_loader.h"
#include "pkm/controllers/registry.h"
#include "pkm/layout.h"
#include "pkm/references/joint_reference.h"
#include "pkm/robots/catalogue.h"
#include "pkm/trajectory/builtin.h"
#include "pkm/trajectory/hold.h"
#include "pkm/trajectory/repeated.h"

namespace pkm::scenarios {
namespace {

namespace fs = std::filesystem;

using Path = std::vector<std::pair<std::string, int>>;

std::string join(const std::vector<std::string_view>& names) {
  std::string out;
  for (auto n : names) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}

controllers::ParameterSet parameter_set(const pkm::config::ControllerSpec& spec) {
  controllers::ParameterSet set;
  for (const auto& p : spec.parameter()) set.set(p.name(), {p.value().begin(), p.value().end()});
  return set;
}

JointVector per_actuator(const google::protobuf::RepeatedField<double>& values, int n) {
  if (values.empty()) return JointVector::Zero(n);
  if (values.size() == 1) return JointVector::Constant(n, values[0]);
  JointVector v(n);
  for (int i = 0; i < n; ++i) v[i] = values[i];
  return v;
}

ParameterVector plant_parameters(const robots::ParallelRobot& robot,
                                 const pkm::config::PlantSpec& plant) {
  ParameterVector phi = robot.nominal_parameters();
  const auto& names = robot.description().parameter_names;
  for (const auto& e : plant.model_error()) {
    const auto it = std::find(names.begin(), names.end(), e.parameter());
    phi[it - names.begin()] *= e.scale();
  }
  return phi;
}

std::unique_ptr<trajectory::Trajectory> build_trajectory(const pkm::config::TrajectorySpec& spec) {
  auto base = trajectory::make_builtin(spec.builtin());
  if (spec.duration_s() > base->duration_s())
    return std::make_unique<trajectory::Repeated>(std::move(base), spec.duration_s());
  return base;
}

}  // namespace

Scenario Scenario::load(const std::filesystem::path& path) {
  Scenario s;
  s.path_ = path;
  const TextProtoFile file(path, s.spec_);
  return validate(std::move(s), file);
}

Scenario Scenario::parse(const std::string& origin, const std::string& text) {
  Scenario s;
  s.path_ = origin;
  const TextProtoFile file(origin, text, s.spec_);
  return validate(std::move(s), file);
}

Scenario Scenario::with_command_loss(const std::string& origin,
                                     const std::string& command_loss) const {
  pkm::config::Scenario spec = spec_;
  (void)TextProtoFile(origin, command_loss,
                      *spec.mutable_plant()->mutable_drives()->mutable_command_loss());
  std::string text;
  google::protobuf::TextFormat::PrintToString(spec, &text);
  return parse(path_.string() + " with command_loss { " + command_loss + " }", text);
}

Scenario Scenario::with_robot_file(const std::string& origin, const fs::path& file) const {
  pkm::config::Scenario spec = spec_;
  spec.clear_robot();
  spec.set_robot_file(fs::absolute(file).lexically_normal().string());
  std::string text;
  google::protobuf::TextFormat::PrintToString(spec, &text);
  return parse(path_.string() + " on " + origin, text);
}

namespace {

using ScenarioSpec = pkm::config::Scenario;  // the file's message

// The robot: a shipped one by name, or one's own file (its path made absolute in `spec`, so
// that a scenario re-parsed from its text finds it). A file's own errors name that file.
std::shared_ptr<const robots::RobotFile> load_robot(ScenarioSpec& spec, const fs::path& path,
                                                    const TextProtoFile& file) {
  if (!spec.robot_file().empty()) {
    if (!spec.robot().empty())
      file.fail({}, "robot_file", -1, "expected robot or robot_file, not both");
    fs::path robot_path = spec.robot_file();
    if (robot_path.is_relative()) robot_path = path.parent_path() / robot_path;
    if (!fs::exists(robot_path))
      file.fail({}, "robot_file", -1, "no such file: " + robot_path.string());
    auto loaded = std::make_shared<const robots::RobotFile>(robots::load_robot_file(robot_path));
    spec.set_robot_file(fs::absolute(robot_path).lexically_normal().string());
    return loaded;
  }
  const auto robots_list = robots::robot_names();
  if (std::find(robots_list.begin(), robots_list.end(), spec.robot()) == robots_list.end())
    file.fail({}, "robot", -1,
              "unknown robot '" + spec.robot() + "'; expected one of: " + join(robots_list) +
                  " (or robot_file: one's own)");
  auto shipped = std::make_shared<robots::RobotFile>();
  shipped->description = robots::robot_description(spec.robot());
  shipped->origin = "robots/" + spec.robot() + ".pbtxt (shipped)";
  return shipped;
}

// The control rate and the trajectory: known names, sane numbers.
void check_rate_and_trajectory(const ScenarioSpec& spec, const TextProtoFile& file) {
  if (spec.rate_hz() < 0 || !std::isfinite(spec.rate_hz()))
    file.fail({}, "rate_hz", -1, "expected a control rate > 0 Hz (or none for the robot's own)");
  if (!spec.has_trajectory()) return;  // open-ended: holds home until stopped
  // Trajectory.
  const auto trajectories = trajectory::builtin_names();
  if (std::find(trajectories.begin(), trajectories.end(), spec.trajectory().builtin()) ==
      trajectories.end())
    file.fail({{"trajectory", -1}}, "builtin", -1,
              "unknown trajectory '" + spec.trajectory().builtin() +
                  "'; expected one of: " + join(trajectories));
  if (!(spec.trajectory().duration_s() >= 0))
    file.fail({{"trajectory", -1}}, "duration_s", -1, "expected a duration ≥ 0 s");
}

// The plant: per-actuator friction, model errors of known parameters, the payload and its
// events, the sensors.
void check_plant(const ScenarioSpec& spec, const robots::ParallelRobot& robot,
                 const TextProtoFile& file) {
  const int n = robot.num_actuators();
  const auto& plant = spec.plant();
  for (const char* field : {"viscous_friction", "coulomb_friction"}) {
    const auto& v = std::string(field) == "viscous_friction" ? plant.viscous_friction()
                                                             : plant.coulomb_friction();
    if (!v.empty() && v.size() != 1 && v.size() != n)
      file.fail({{"plant", -1}}, field, 0,
                "expected 1 or " + std::to_string(n) + " values (one per actuator of " +
                    robot.name() + "), got " + std::to_string(v.size()));
    for (int i = 0; i < v.size(); ++i)
      if (!(v[i] >= 0)) file.fail({{"plant", -1}}, field, i, "expected a friction coefficient ≥ 0");
  }
  const auto& names = robot.description().parameter_names;
  for (int i = 0; i < plant.model_error_size(); ++i) {
    const auto& e = plant.model_error(i);
    if (std::find(names.begin(), names.end(), e.parameter()) == names.end()) {
      std::vector<std::string_view> valid(names.begin(), names.end());
      file.fail({{"plant", -1}, {"model_error", i}}, "parameter", -1,
                "unknown parameter '" + e.parameter() + "' of " + robot.name() +
                    "; expected one of: " + join(valid));
    }
    if (!(e.scale() > 0))
      file.fail({{"plant", -1}, {"model_error", i}}, "scale", -1, "expected a scale > 0");
  }
  if (!(plant.payload_mass_kg() >= 0))
    file.fail({{"plant", -1}}, "payload_mass_kg", -1, "expected a mass ≥ 0 kg");
  double last_event = 0;
  for (int i = 0; i < plant.payload_event_size(); ++i) {
    const auto& e = plant.payload_event(i);
    if (!(e.time_s() >= last_event) || !(e.mass_kg() >= 0))
      file.fail({{"plant", -1}, {"payload_event", i}}, "time_s", -1,
                "expected events in time order with masses ≥ 0 kg");
    last_event = e.time_s();
  }
  const auto& sensors = plant.sensors();
  if (sensors.encoder_counts_per_turn() < 0 || sensors.encoder_counts_per_mm() < 0 ||
      sensors.position_noise_std() < 0 || sensors.velocity_filter_hz() < 0)
    file.fail({{"plant", -1}}, "sensors", -1, "expected sensor figures ≥ 0");
}

// The controllers: one or a pair, known laws, constructed once here so that every parameter
// error surfaces before any run.
// Each controller's plugin (if it names one) found from the scenario's folder, its path made
// absolute in `spec` (as the robot file's).
void find_plugins(ScenarioSpec& spec, const fs::path& path, const TextProtoFile& file) {
  for (int i = 0; i < spec.controller_size(); ++i) {
    auto& c = *spec.mutable_controller(i);
    if (c.plugin().empty()) continue;
    try {
      c.set_plugin(controllers::find_plugin(c.plugin(), path.parent_path()).string());
    } catch (const controllers::PluginError& e) {
      file.fail({{"controller", i}}, "plugin", -1, e.what());
    }
  }
}

// The controllers: one or a pair, known laws (built in, or their plugin's), constructed once
// here so that every parameter or plugin error surfaces before any run.
void check_controllers(const ScenarioSpec& spec, const robots::ParallelRobot& robot,
                       const TextProtoFile& file) {
  if (spec.controller_size() < 1 || spec.controller_size() > 2)
    file.fail({}, "controller", 0,
              "expected one controller, or a pair (baseline first, proposed second)");
  const auto laws = controllers::law_names();
  for (int i = 0; i < spec.controller_size(); ++i) {
    const auto& c = spec.controller(i);
    if (c.plugin().empty() && std::find(laws.begin(), laws.end(), c.law()) == laws.end())
      file.fail({{"controller", i}}, "law", -1,
                "unknown law '" + c.law() + "'; expected one of: " + join(laws) +
                    " (or a plugin's: plugin: \"libmy_laws.so\")");
    try {
      (void)controllers::make_controller(c.law(), robot, parameter_set(c), c.plugin());
    } catch (const controllers::ParameterError& e) {
      file.fail({{"controller", i}}, "parameter", 0, e.what());
    } catch (const controllers::PluginError& e) {
      file.fail({{"controller", i}}, "plugin", -1, e.what());
    }
  }
}

// The drives' loss model and horizon, and the trajectory feasible on the robot with its payload
// (one pass is enough: repetitions revisit the same samples), before any motion.
// The model a motion is checked on before it moves: the plant's parameters with its payload.
ParameterVector feasibility_parameters_of(const robots::ParallelRobot& robot,
                                          const pkm::config::PlantSpec& plant) {
  return references::parameters_with_payload(robot, plant_parameters(robot, plant),
                                             plant.payload_mass_kg(), plant.payload_inertia_kgm2());
}

void check_drives_and_feasibility(const ScenarioSpec& spec, const robots::ParallelRobot& robot,
                                  const TextProtoFile& file) {
  const auto& plant = spec.plant();
  // Open-ended: the home pose held (a second of it: the check samples what it is given).
  const std::unique_ptr<trajectory::Trajectory> one_pass =
      spec.has_trajectory() ? trajectory::make_builtin(spec.trajectory().builtin())
                            : std::make_unique<trajectory::Hold>(1.0);
  const auto phi = feasibility_parameters_of(robot, plant);
  const double rate = spec.rate_hz() > 0 ? spec.rate_hz() : robot.description().control_rate_hz;
  // The loss model must be a model (a probability, a burst shorter than its period).
  const auto& drives = plant.drives();
  if (const auto e = command_loss_error(drives.command_loss(), rate))
    file.fail({{"plant", -1}, {"drives", -1}, {"command_loss", -1}}, e->first, -1, e->second);
  if (drives.has_reference_horizon_s() &&
      !(drives.reference_horizon_s() >= 0 && drives.reference_horizon_s() <= 1))
    file.fail({{"plant", -1}, {"drives", -1}}, "reference_horizon_s", -1,
              "expected a horizon in [0, 1] s");
  const auto report = references::check_feasibility(robot, *one_pass, phi, rate);
  if (!report.feasible)
    file.fail({{"trajectory", -1}}, "builtin", -1,
              "trajectory infeasible on " + robot.name() + ": " + report.failure);
}

}  // namespace

Scenario Scenario::validate(Scenario s, const TextProtoFile& file) {
  s.robot_ = load_robot(s.spec_, s.path_, file);
  const auto& spec = s.spec_;
  check_rate_and_trajectory(spec, file);
  const robots::ParallelRobot robot = s.robot();
  check_plant(spec, robot, file);
  find_plugins(s.spec_, s.path_, file);
  check_controllers(spec, robot, file);
  check_drives_and_feasibility(spec, robot, file);
  return s;
}

std::optional<std::pair<std::string, std::string>> command_loss_error(
    const pkm::config::CommandLoss& loss, double rate) {
  if (!(loss.drop_probability() >= 0 && loss.drop_probability() < 1))
    return std::pair{"drop_probability", "expected a probability in [0, 1)"};
  if (loss.burst_cycles() < 0 || !(loss.burst_every_s() >= 0))
    return std::pair{"burst_cycles", "expected burst_cycles ≥ 0 and burst_every_s ≥ 0"};
  if (loss.burst_cycles() > 0 && !(loss.burst_every_s() * rate > loss.burst_cycles()))
    return std::pair{"burst_every_s", "expected a period longer than the burst (" +
                                          std::to_string(loss.burst_cycles()) + " cycles at " +
                                          std::to_string(rate) + " Hz)"};
  const int delay_max = std::max(1, static_cast<int>(0.5 * rate));
  if (loss.delay_cycles() < 0 || loss.delay_cycles() > delay_max)
    return std::pair{"delay_cycles",
                     "expected a cycle count from 0 to " + std::to_string(delay_max) + " (0.5 s)"};
  if (loss.delay_cycles() > 0 && !(loss.delay_probability() > 0 && loss.delay_probability() <= 1))
    return std::pair{"delay_probability", "expected a probability in (0, 1] with delay_cycles"};
  if (loss.delay_cycles() == 0 && loss.delay_probability() != 0)
    return std::pair{"delay_cycles", "expected a delay ≥ 1 cycle with delay_probability"};
  return std::nullopt;
}

robots::PlantDynamics Scenario::make_plant() const {
  const robots::ParallelRobot model = robot();
  const auto& plant_spec = spec_.plant();
  const int n = model.num_actuators();
  robots::PlantRealism realism;
  realism.link_inertia = plant_spec.link_inertia();
  realism.viscous_friction = per_actuator(plant_spec.viscous_friction(), n);
  realism.coulomb_friction = per_actuator(plant_spec.coulomb_friction(), n);
  if (plant_spec.coulomb_smoothing_velocity() > 0)
    realism.coulomb_smoothing_velocity = plant_spec.coulomb_smoothing_velocity();
  realism.payload_mass_kg = plant_spec.payload_mass_kg();
  realism.payload_inertia_kgm2 = plant_spec.payload_inertia_kgm2();
  return robots::PlantDynamics(model, plant_parameters(model, plant_spec), realism);
}

sim::SensorActuatorRealism Scenario::sensors_and_drives() const {
  const auto& plant_spec = spec_.plant();
  const robots::ParallelRobot model = robot();
  sim::SensorActuatorRealism sensors;
  const bool rotary = model.description().chains[0].kind == robots::ActuatorKind::kRotary;
  // The scenario's sensors, else the robot's own (its file's sensors).
  const auto& ss = plant_spec.has_sensors() ? plant_spec.sensors() : robot_->spec.sensors();
  sensors.encoder_counts_per_unit =
      rotary ? ss.encoder_counts_per_turn() / (2 * M_PI) : ss.encoder_counts_per_mm() * 1e3;
  sensors.position_noise_std = ss.position_noise_std();
  sensors.velocity_filter_hz = ss.velocity_filter_hz();
  sensors.seed = ss.seed() ? ss.seed() : 1;
  sensors.saturate = plant_spec.drives().has_saturate() ? plant_spec.drives().saturate() : true;
  sensors.one_sample_delay = plant_spec.drives().one_sample_delay();
  const auto& drives = plant_spec.drives();
  const auto& loss = drives.command_loss();
  sensors.command_loss = {loss.drop_probability(),  loss.burst_cycles(),
                          loss.burst_every_s(),     loss.delay_cycles(),
                          loss.delay_probability(), loss.seed() ? loss.seed() : 1};
  sensors.torque_pd = drives.command() == pkm::config::DriveSpec::TORQUE_PD;
  if (drives.has_reference_horizon_s()) sensors.reference_horizon_s = drives.reference_horizon_s();
  return sensors;
}

std::vector<sim::PayloadEvent> Scenario::payload_events() const {
  std::vector<sim::PayloadEvent> events;
  for (const auto& e : spec_.plant().payload_event())
    events.push_back({e.time_s(), e.mass_kg(), e.inertia_kgm2()});
  return events;
}

std::unique_ptr<controllers::Controller> Scenario::make_law(int index) const {
  const auto& cs = spec_.controller(index);
  return controllers::make_controller(cs.law(), robot(), parameter_set(cs), cs.plugin());
}

std::unique_ptr<trajectory::Trajectory> Scenario::make_trajectory() const {
  if (open_ended()) return std::make_unique<trajectory::Hold>();
  return build_trajectory(spec_.trajectory());
}

ParameterVector Scenario::feasibility_parameters() const {
  return feasibility_parameters_of(robot(), spec_.plant());
}

long long Scenario::samples() const {
  if (open_ended()) return kOpenEndedSamples;
  return static_cast<long long>(std::floor(make_trajectory()->duration_s() * rate_hz() + 1e-9)) + 1;
}

double Scenario::rate_hz() const {
  return spec_.rate_hz() > 0 ? spec_.rate_hz() : robot_->description.control_rate_hz;
}

ScenarioResult Scenario::run(const std::filesystem::path& csv_dir) const {
  if (open_ended())
    throw ConfigError(path_.string() +
                      ": no trajectory: an open-ended scenario (the cell holds its pose until "
                      "stopped) runs as a cell (pkmctl launch), not in-process");
  const auto& spec = spec_;
  const robots::ParallelRobot model = robot();
  const auto& plant_spec = spec.plant();
  const int n = model.num_actuators();
  const ParameterVector truth = plant_parameters(model, plant_spec);
  ScenarioResult result;
  result.name = spec.name();
  result.robot = robot_name();
  result.trajectory = spec.trajectory().builtin();
  result.experiment = spec.experiment();
  result.rate_hz = spec.rate_hz() > 0 ? spec.rate_hz() : model.description().control_rate_hz;
  for (int c = 0; c < spec.controller_size(); ++c) {
    const auto& cs = spec.controller(c);
    auto trajectory = make_trajectory();
    result.duration_s = trajectory->duration_s();
    std::vector<sim::PayloadEvent> events = payload_events();
    sim::ClosedLoop loop(make_plant(), make_law(c), std::move(trajectory), result.rate_hz,
                         sensors_and_drives(), events);
    ControllerResult cr;
    cr.label = cs.label().empty() ? cs.law() : cs.label();
    cr.law = cs.law();
    std::ofstream csv;
    if (!csv_dir.empty()) {
      std::filesystem::create_directories(csv_dir);
      csv.open(csv_dir / (spec.name() + "_" + cr.label + ".csv"));
      csv << "t_s";
      for (int j = 0; j < model.num_dof(); ++j) csv << ",Xd" << j << ",X" << j;
      for (int i = 0; i < n; ++i) csv << ",qd" << i << ",q" << i << ",effort" << i;
      csv << "\n";
      csv.precision(17);
    }
    cr.run = loop.run(
        csv_dir.empty() ? std::function<void(const sim::Sample&)>{} : [&](const sim::Sample& s) {
          csv << s.time_s;
          for (int j = 0; j < s.X_true.size(); ++j)
            csv << ',' << s.X_desired[j] << ',' << s.X_true[j];
          for (int i = 0; i < s.q_true.size(); ++i)
            csv << ',' << s.q_desired[i] << ',' << s.q_true[i] << ',' << s.effort[i];
          csv << '\n';
        });
    // Estimates against the plant's truth (payload included: what the estimate should reach).
    double mass = plant_spec.payload_mass_kg(), inertia = plant_spec.payload_inertia_kgm2();
    if (!events.empty()) mass = events.back().mass_kg, inertia = events.back().inertia_kgm2;
    const ParameterVector truth_now =
        references::parameters_with_payload(model, truth, mass, inertia);
    const auto& names = model.description().parameter_names;
    for (const auto& d : cr.run.final_diagnostics) {
      if (d.name.rfind("phi_hat[", 0) != 0 && d.name.rfind("theta_hat", 0) != 0 &&
          d.name.rfind("sigma_hat", 0) != 0)
        continue;
      EstimateReport e{d.name, d.value, false, 0.0};
      for (std::size_t p = 0; p < names.size(); ++p)
        if (d.name == "phi_hat[" + names[p] + "]")
          e.has_true_value = true, e.true_value = truth_now[p];
      cr.estimates.push_back(e);
    }
    result.controllers.push_back(std::move(cr));
  }
  if (result.controllers.size() == 2) {
    const auto& a = result.controllers[0].run;
    const auto& b = result.controllers[1].run;
    auto pct = [](double base, double prop) {
      return base > 0 ? 100.0 * (base - prop) / base : 0.0;
    };
    result.has_improvement = true;
    result.improvement_translation_pct = pct(a.rmse_translation_mm, b.rmse_translation_mm);
    result.improvement_rotation_pct = pct(a.rmse_rotation_deg, b.rmse_rotation_deg);
    result.improvement_joint_pct = pct(a.rmse_joint, b.rmse_joint);
  }
  return result;
}

std::vector<std::filesystem::path> shipped_scenarios() {
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  for (const auto& entry :
       std::filesystem::directory_iterator(layout::shipped_file("scenarios/files"), ec))
    if (entry.path().extension() == ".pbtxt") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

namespace {
std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}
}  // namespace

std::string to_json(const ScenarioResult& r) {
  std::ostringstream o;
  o << "{\"scenario\": " << quoted(r.name) << ", \"experiment\": " << r.experiment
    << ", \"robot\": " << quoted(r.robot) << ", \"trajectory\": " << quoted(r.trajectory)
    << ", \"rate_hz\": " << number(r.rate_hz) << ", \"duration_s\": " << number(r.duration_s)
    << ", \"controllers\": [";
  for (std::size_t i = 0; i < r.controllers.size(); ++i) {
    const auto& c = r.controllers[i];
    o << (i ? ", " : "") << "{\"label\": " << quoted(c.label) << ", \"law\": " << quoted(c.law)
      << ", \"samples\": " << c.run.samples
      << ", \"rmse_translation_mm\": " << number(c.run.rmse_translation_mm)
      << ", \"rmse_rotation_deg\": " << number(c.run.rmse_rotation_deg)
      << ", \"rmse_joint\": " << number(c.run.rmse_joint) << ", \"max_abs_effort\": [";
    for (int k = 0; k < c.run.max_abs_effort.size(); ++k)
      o << (k ? ", " : "") << number(c.run.max_abs_effort[k]);
    o << "], \"rms_internal_force\": " << number(c.run.rms_internal_force)
      << ", \"saturated_fraction\": " << number(c.run.saturated_fraction)
      << ", \"plant_fault\": " << (c.run.plant_fault ? "true" : "false")
      << ", \"fault\": " << quoted(c.run.fault) << ", \"estimates\": [";
    for (std::size_t k = 0; k < c.estimates.size(); ++k) {
      const auto& e = c.estimates[k];
      o << (k ? ", " : "") << "{\"name\": " << quoted(e.name)
        << ", \"final\": " << number(e.final_value)
        << ", \"true\": " << (e.has_true_value ? number(e.true_value) : "null") << "}";
    }
    o << "]}";
  }
  o << "]";
  if (r.has_improvement)
    o << ", \"improvement_pct\": {\"translation\": " << number(r.improvement_translation_pct)
      << ", \"rotation\": " << number(r.improvement_rotation_pct)
      << ", \"joint\": " << number(r.improvement_joint_pct) << "}";
  o << "}";
  return o.str();
}

std::string to_table(const ScenarioResult& r) {
  std::ostringstream o;
  char line[512];
  std::snprintf(line, sizeof line, "%s (experiment %d): %s on %s, %.1f s at %g Hz\n",
                r.name.c_str(), r.experiment, r.trajectory.c_str(), r.robot.c_str(), r.duration_s,
                r.rate_hz);
  o << line;
  std::snprintf(line, sizeof line, "  %-16s %12s %12s %12s %12s %10s  %s\n", "controller",
                "RMSE_T [mm]", "RMSE_R [deg]", "RMSE_J", "RMS Γint", "saturated",
                "max |Γ| per actuator");
  o << line;
  for (const auto& c : r.controllers) {
    std::string efforts;
    for (int k = 0; k < c.run.max_abs_effort.size(); ++k)
      efforts += (k ? " " : "") + number(std::round(c.run.max_abs_effort[k] * 100) / 100);
    std::snprintf(line, sizeof line, "  %-16s %12.4f %12.4f %12.4f %12.3f %9.2f%%  %s%s\n",
                  c.label.c_str(), c.run.rmse_translation_mm, c.run.rmse_rotation_deg,
                  c.run.rmse_joint, c.run.rms_internal_force, 100 * c.run.saturated_fraction,
                  efforts.c_str(), c.run.plant_fault ? ("  FAULT: " + c.run.fault).c_str() : "");
    o << line;
  }
  if (r.has_improvement) {
    std::snprintf(line, sizeof line, "  %-16s %11.1f%% %11.1f%% %11.1f%%\n", "improvement",
                  r.improvement_translation_pct, r.improvement_rotation_pct,
                  r.improvement_joint_pct);
    o << line;
  }
  for (const auto& c : r.controllers)
    for (const auto& e : c.estimates) {
      if (e.has_true_value)
        std::snprintf(line, sizeof line, "  %s %s = %.5g (plant %.5g)\n", c.label.c_str(),
                      e.name.c_str(), e.final_value, e.true_value);
      else
        std::snprintf(line, sizeof line, "  %s %s = %.5g\n", c.label.c_str(), e.name.c_str(),
                      e.final_value);
      o << line;
    }
  return o.str();
}

std::string markdown_header() {
  return "| # | robot, condition | baseline → proposed | RMSE_T [mm] | RMSE_R [deg] | RMSE_J | "
         "improvement T / R / J |\n|---|---|---|---|---|---|---|\n";
}

std::string to_markdown_row(const ScenarioResult& r, const std::string& description) {
  auto pair = [&](auto field, int digits) {
    std::string out;
    char buf[64];
    for (std::size_t i = 0; i < r.controllers.size(); ++i) {
      std::snprintf(buf, sizeof buf, "%.*f", digits, field(r.controllers[i].run));
      out += (i ? " → " : "") + std::string(buf);
    }
    return out;
  };
  std::string names;
  for (std::size_t i = 0; i < r.controllers.size(); ++i)
    names += (i ? " → " : "") + r.controllers[i].label;
  char improvement[96] = "—";
  if (r.has_improvement)
    std::snprintf(improvement, sizeof improvement, "%+.1f %% / %+.1f %% / %+.1f %%",
                  r.improvement_translation_pct, r.improvement_rotation_pct,
                  r.improvement_joint_pct);
  return "| " + std::to_string(r.experiment) + " | " + description + " | " + names + " | " +
         pair([](const sim::RunResult& x) { return x.rmse_translation_mm; }, 4) + " | " +
         pair([](const sim::RunResult& x) { return x.rmse_rotation_deg; }, 4) + " | " +
         pair([](const sim::RunResult& x) { return x.rmse_joint; }, 4) + " | " + improvement +
         " |\n";
}

std::string loss_table_header(const std::string& loss, double bound) {
  char line[512];
  std::snprintf(
      line, sizeof line,
      "| # | robot | controller | RMSE_T lossless [mm] | RMSE_T, %s [mm] | ratio (≤ %.2g) | "
      "run |\n|---|---|---|---|---|---|---|\n",
      loss.c_str(), bound);
  return line;
}

std::string to_loss_table_rows(const Scenario& scenario, const ScenarioResult& lossless,
                               const ScenarioResult& lossy, double bound) {
  std::string out;
  for (std::size_t i = 0; i < lossy.controllers.size() && i < lossless.controllers.size(); ++i) {
    const auto& a = lossless.controllers[i].run;
    const auto& b = lossy.controllers[i].run;
    const double ratio = b.rmse_translation_mm / a.rmse_translation_mm;
    const bool ok = !b.plant_fault && ratio <= bound;
    char line[512];
    std::snprintf(line, sizeof line, "| %d | %s | %s | %.4f | %.4f | %.2f | %s |\n",
                  scenario.spec().experiment(), scenario.robot_name().c_str(),
                  lossy.controllers[i].label.c_str(), a.rmse_translation_mm, b.rmse_translation_mm,
                  ratio,
                  b.plant_fault ? ("**" + b.fault + "**").c_str()
                  : ok          ? "ok"
                                : "**over**");
    out += line;
  }
  return out;
}

}  // namespace pkm::scenarios
