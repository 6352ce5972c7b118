#include "pkm/robots/robot_file.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "pkm/robots/parallel_robot.h"

namespace pkm::robots {
namespace {

using Path = std::vector<std::pair<std::string, int>>;
using config::TextProtoFile;
namespace pc = pkm::config;

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

Eigen::Vector3d vec(const pc::Vector3& v) {
  return {v.x(), v.y(), v.z()};
}

Xyza offsets(const pc::PoseOffset& o) {
  Xyza x;
  x << o.x(), o.y(), o.z(), o.alpha();
  return x;
}

// Refuses at `field`'s place, naming it ("chain[1].link_length_m: expected …"): a missing field
// has no place of its own, so the loader points at the enclosing message.
[[noreturn]] void refuse(const TextProtoFile& file, const Path& at, const std::string& field,
                         int index, const std::string& what) {
  std::string name;
  for (const auto& [f, i] : at) name += f + (i >= 0 ? "[" + std::to_string(i) + "]" : "") + ".";
  name += field + (index >= 0 ? "[" + std::to_string(index) + "]" : "");
  file.fail(at, field, index, name + ": " + what);
}

// Φ by name: the index of `name`, −1 for "", or a refusal naming the field.
int parameter_index(const pc::Robot& spec, const std::string& name, const TextProtoFile& file,
                    const Path& at, const char* field, bool required) {
  if (name.empty()) {
    if (required) refuse(file, at, field, -1, "expected the name of one of the robot's parameters");
    return -1;
  }
  for (int i = 0; i < spec.parameter_size(); ++i)
    if (spec.parameter(i).name() == name) return i;
  std::string names;
  for (const auto& p : spec.parameter()) names += (names.empty() ? "" : ", ") + p.name();
  refuse(file, at, field, -1, "no parameter '" + name + "'; expected one of: " + names);
}

std::vector<Axis> read_axes(const pc::Robot& spec, const TextProtoFile& file) {
  if (spec.axis_size() == 0)
    refuse(file, {}, "axis", -1, "expected the robot's pose axes (X, Y, Z, ALPHA)");
  std::vector<Axis> axes;
  int last = 0;
  for (int i = 0; i < spec.axis_size(); ++i) {
    const int a = spec.axis(i);
    if (a == pc::AXIS_UNSPECIFIED || a <= last)
      refuse(file, {}, "axis", i, "expected axes in the order X, Y, Z, ALPHA, each once");
    last = a;
    axes.push_back(static_cast<Axis>(a - 1));
  }
  return axes;
}

ChainDescription read_chain(const pc::Robot& spec, int index, const TextProtoFile& file) {
  const auto& c = spec.chain(index);
  const Path at{{"chain", index}};
  const auto need = [&](bool ok, const char* field, const std::string& what) {
    if (!ok) refuse(file, at, field, -1, what);
  };
  ChainDescription d;
  need(c.actuator() != pc::ACTUATOR_UNSPECIFIED, "actuator", "expected ROTARY or LINEAR");
  d.kind = c.actuator() == pc::ROTARY ? ActuatorKind::kRotary : ActuatorKind::kLinear;
  d.origin_m = vec(c.origin_m());
  d.u = vec(c.u());
  need(std::abs(d.u.norm() - 1.0) < 1e-9, "u", "expected a unit vector");
  if (d.kind == ActuatorKind::kRotary) {
    d.w = vec(c.w());
    need(std::abs(d.w.norm() - 1.0) < 1e-9 && std::abs(d.u.dot(d.w)) < 1e-9, "w",
         "expected a unit vector ⊥ u (the arm's direction at q = +π/2)");
    need(c.arm_length_m() > 0, "arm_length_m", "expected the arm's length > 0 m");
  } else {
    need(c.has_joint_min() && c.has_joint_max(), "joint_min",
         "expected the rail's stroke: joint_min and joint_max (m)");
  }
  d.arm_length_m = c.arm_length_m();
  need(c.link_length_m() > 0, "link_length_m", "expected the link's length > 0 m");
  d.link_length_m = c.link_length_m();
  d.attachment_m = vec(c.attachment_m());
  d.plate_slide = c.plate_slide();
  if (spec.platform() == pc::ARTICULATED_PLATE)
    need(std::abs(d.plate_slide) == 0.5, "plate_slide",
         "expected +0.5 or −0.5 on an articulated plate");
  need(c.branch() == 1 || c.branch() == -1, "branch", "expected +1 or −1");
  d.branch = c.branch();
  if (c.has_joint_min()) d.joint_min = c.joint_min();
  if (c.has_joint_max()) d.joint_max = c.joint_max();
  need(d.joint_min < d.joint_max, "joint_max", "expected joint_max > joint_min");
  need(c.effort_limit() > 0 && std::isfinite(c.effort_limit()), "effort_limit",
       "expected the actuator's effort limit > 0 (N·m or N)");
  d.effort_limit = c.effort_limit();
  need(c.velocity_limit() >= 0, "velocity_limit", "expected a velocity limit ≥ 0 (0: not stated)");
  d.velocity_limit = c.velocity_limit();
  d.inertia_parameter =
      parameter_index(spec, c.inertia_parameter(), file, at, "inertia_parameter", true);
  d.gravity_parameter =
      parameter_index(spec, c.gravity_parameter(), file, at, "gravity_parameter", false);
  need(c.link_mass_kg() >= 0, "link_mass_kg", "expected a mass ≥ 0 kg");
  need(c.link_central_inertia_kgm2() >= 0, "link_central_inertia_kgm2", "expected an inertia ≥ 0");
  d.link_mass_kg = c.link_mass_kg();
  d.link_central_inertia_kgm2 = c.link_central_inertia_kgm2();
  return d;
}

void read_parameters(const pc::Robot& spec, RobotDescription& d, const TextProtoFile& file) {
  if (spec.parameter_size() == 0 || spec.parameter_size() > kMaxParameters)
    refuse(file, {}, "parameter", -1,
           "expected the dynamic parameters Φ (name and value), 1 to " +
               std::to_string(kMaxParameters) + " of them");
  for (int i = 0; i < spec.parameter_size(); ++i) {
    const auto& p = spec.parameter(i);
    if (p.name().empty()) refuse(file, {{"parameter", i}}, "name", -1, "expected a name");
    for (int j = 0; j < i; ++j)
      if (spec.parameter(j).name() == p.name())
        refuse(file, {{"parameter", i}}, "name", -1, "parameter '" + p.name() + "' named twice");
    if (!(p.value() > 0) || !std::isfinite(p.value()))
      refuse(file, {{"parameter", i}}, "value", -1,
             "expected " + p.name() + " > 0 (a mass, inertia or gravity moment), got " +
                 fmt(p.value()));
    d.parameter_names.push_back(p.name());
  }
  d.nominal_parameters.resize(spec.parameter_size());
  for (int i = 0; i < spec.parameter_size(); ++i)
    d.nominal_parameters[i] = spec.parameter(i).value();
  d.platform_mass_parameter = parameter_index(spec, spec.platform_mass_parameter(), file, {},
                                              "platform_mass_parameter", true);
  const bool turns = std::find(d.axes.begin(), d.axes.end(), Axis::kAlpha) != d.axes.end();
  d.platform_inertia_parameter = parameter_index(spec, spec.platform_inertia_parameter(), file, {},
                                                 "platform_inertia_parameter", turns);
}

void read_workspace(const pc::Robot& spec, RobotDescription& d, const TextProtoFile& file) {
  const auto& w = spec.workspace();
  d.workspace_min = offsets(w.min());
  d.workspace_max = offsets(w.max());
  static const char* kNames[4] = {"x", "y", "z", "alpha"};
  for (int a = 0; a < 4; ++a) {
    const bool has = std::find(d.axes.begin(), d.axes.end(), static_cast<Axis>(a)) != d.axes.end();
    if (!(d.workspace_min[a] <= 0 && d.workspace_max[a] >= 0) ||
        (!has && (d.workspace_min[a] != 0 || d.workspace_max[a] != 0)))
      refuse(file, {{"workspace", -1}, {"max", -1}}, kNames[a], -1,
             "expected min ≤ 0 ≤ max around home (0 for an axis the robot lacks)");
  }
  if (w.max_condition_number() != 0) d.max_condition_number = w.max_condition_number();
  if (w.min_transmission() != 0) d.min_transmission = w.min_transmission();
  if (!(d.max_condition_number > 1))
    refuse(file, {{"workspace", -1}}, "max_condition_number", -1, "expected a bound > 1");
  if (!(d.min_transmission > 0 && d.min_transmission < 1))
    refuse(file, {{"workspace", -1}}, "min_transmission", -1, "expected a bound in (0, 1)");
}

void read_tuning(const pc::Robot& spec, RobotDescription& d, const TextProtoFile& file) {
  const auto& t = spec.tuning();
  if (!(t.reference_inertia() >= 0) || !(t.bandwidth_hz() >= 0))
    refuse(file, {{"tuning", -1}}, "reference_inertia", -1, "expected values ≥ 0 (0: derived)");
  d.tuning.reference_inertia = t.reference_inertia();
  d.tuning.bandwidth_hz = t.bandwidth_hz();
  d.tuning.adaptation_gain.assign(t.adaptation_gain().begin(), t.adaptation_gain().end());
  // The L1 values by their field names (the law's parameter names), in the schema's order.
  const auto& l1 = t.l1();
  const auto* reflection = l1.GetReflection();
  for (int i = 0; i < l1.GetDescriptor()->field_count(); ++i) {
    const auto* field = l1.GetDescriptor()->field(i);
    if (reflection->HasField(l1, field))
      d.tuning.l1.emplace_back(field->name(), reflection->GetDouble(l1, field));
  }
}

void read_scalars(const pc::Robot& spec, RobotDescription& d, const TextProtoFile& file) {
  d.name = spec.name();
  if (d.name.empty() ||
      d.name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") != std::string::npos)
    refuse(file, {}, "name", -1, "expected a name of lower-case letters, digits and _");
  if (spec.platform() == pc::PLATFORM_UNSPECIFIED)
    refuse(file, {}, "platform", -1, "expected TRANSLATING, RIGID_ROTATING or ARTICULATED_PLATE");
  d.platform = static_cast<PlatformKind>(spec.platform() - 1);
  d.plate_ratio_m = spec.plate_ratio_m();
  if (spec.platform() == pc::ARTICULATED_PLATE && !(d.plate_ratio_m > 0))
    refuse(file, {}, "plate_ratio_m", -1, "expected ρ > 0 m on an articulated plate");
  if (spec.has_gravity_mps2()) d.gravity_mps2 = vec(spec.gravity_mps2());
  if (!(spec.control_rate_hz() > 0))
    refuse(file, {}, "control_rate_hz", -1, "expected the robot's control rate > 0 Hz");
  d.control_rate_hz = spec.control_rate_hz();
  if (!(spec.characteristic_length_m() > 0))
    refuse(file, {}, "characteristic_length_m", -1, "expected a length > 0 m");
  d.characteristic_length_m = spec.characteristic_length_m();
  d.geometry_note = spec.geometry_note();
}

// Its encoders (used when a scenario's plant names none): figures ≥ 0, on the joints it has.
void check_sensors(const pc::Robot& spec, const TextProtoFile& file) {
  const auto& s = spec.sensors();
  const Path at{{"sensors", -1}};
  const auto need = [&](double v, const char* field, const char* what) {
    if (!(v >= 0) || !std::isfinite(v)) refuse(file, at, field, -1, what);
  };
  need(s.encoder_counts_per_turn(), "encoder_counts_per_turn", "expected counts per turn ≥ 0");
  need(s.encoder_counts_per_mm(), "encoder_counts_per_mm", "expected counts per mm ≥ 0");
  need(s.position_noise_std(), "position_noise_std", "expected a standard deviation ≥ 0");
  need(s.velocity_filter_hz(), "velocity_filter_hz", "expected a cut-off ≥ 0 Hz (0: ideal)");
  const bool rotary = spec.chain_size() > 0 && spec.chain(0).actuator() == pc::ROTARY;
  if (rotary && s.encoder_counts_per_mm() > 0)
    refuse(file, at, "encoder_counts_per_mm", -1,
           "a rotary robot's encoders count per turn (encoder_counts_per_turn)");
  if (!rotary && s.encoder_counts_per_turn() > 0)
    refuse(file, at, "encoder_counts_per_turn", -1,
           "a linear robot's encoders count per mm (encoder_counts_per_mm)");
}

RobotDescription to_description(const pc::Robot& spec, const TextProtoFile& file) {
  RobotDescription d;
  read_scalars(spec, d, file);
  d.axes = read_axes(spec, file);
  const int m = static_cast<int>(d.axes.size());
  if (spec.home_size() != m)
    refuse(file, {}, "home", -1,
           "expected " + std::to_string(m) + " values (one per axis), got " +
               std::to_string(spec.home_size()));
  d.home.resize(m);
  for (int i = 0; i < m; ++i) d.home[i] = spec.home(i);
  if (spec.chain_size() < m || spec.chain_size() > kMaxActuators)
    refuse(file, {}, "chain", -1,
           "expected " + std::to_string(m) + " to " + std::to_string(kMaxActuators) +
               " chains, got " + std::to_string(spec.chain_size()));
  read_parameters(spec, d, file);
  for (int i = 0; i < spec.chain_size(); ++i) d.chains.push_back(read_chain(spec, i, file));
  read_workspace(spec, d, file);
  read_tuning(spec, d, file);
  check_sensors(spec, file);
  return d;
}

// The robot as a machine: it closes at home, and its workspace box holds up (check_workspace).
void check_machine(const RobotDescription& d, const TextProtoFile& file) {
  try {
    const ParallelRobot robot(d);
  } catch (const RobotError& e) {
    refuse(file, {}, "home", -1, e.what());
  }
  try {
    (void)check_workspace(d);
  } catch (const RobotError& e) {
    refuse(file, {}, "workspace", -1, e.what());
  }
}

RobotFile finish(pc::Robot spec, std::string origin, const TextProtoFile& file) {
  RobotFile out;
  out.description = to_description(spec, file);
  check_machine(out.description, file);
  out.spec = std::move(spec);
  out.origin = std::move(origin);
  return out;
}

}  // namespace

RobotFile load_robot_file(const std::filesystem::path& path) {
  pc::Robot spec;
  const TextProtoFile file(path, spec);
  return finish(std::move(spec), path.string(), file);
}

RobotFile parse_robot(const std::string& origin, const std::string& text) {
  pc::Robot spec;
  const TextProtoFile file(origin, text, spec);
  return finish(std::move(spec), origin, file);
}

}  // namespace pkm::robots
