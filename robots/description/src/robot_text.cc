#include <google/protobuf/text_format.h>

#include "pkm/robots/robot_file.h"

namespace pkm::robots {
namespace {

namespace pc = pkm::config;

void set_vec(pc::Vector3* out, const Eigen::Vector3d& v) {
  out->set_x(v.x());
  out->set_y(v.y());
  out->set_z(v.z());
}

void set_offsets(pc::PoseOffset* out, const Xyza& x) {
  out->set_x(x[0]);
  out->set_y(x[1]);
  out->set_z(x[2]);
  out->set_alpha(x[3]);
}

const std::string& name_of(const RobotDescription& d, int index) {
  static const std::string none;
  return index < 0 ? none : d.parameter_names[index];
}

void write_chain(const RobotDescription& d, const ChainDescription& c, pc::Chain* out) {
  const bool rotary = c.kind == ActuatorKind::kRotary;
  out->set_actuator(rotary ? pc::ROTARY : pc::LINEAR);
  set_vec(out->mutable_origin_m(), c.origin_m);
  set_vec(out->mutable_u(), c.u);
  if (rotary) {
    set_vec(out->mutable_w(), c.w);
    out->set_arm_length_m(c.arm_length_m);
  }
  out->set_link_length_m(c.link_length_m);
  set_vec(out->mutable_attachment_m(), c.attachment_m);
  out->set_plate_slide(c.plate_slide);
  out->set_branch(c.branch);
  out->set_joint_min(c.joint_min);
  out->set_joint_max(c.joint_max);
  out->set_effort_limit(c.effort_limit);
  out->set_velocity_limit(c.velocity_limit);
  out->set_inertia_parameter(name_of(d, c.inertia_parameter));
  out->set_gravity_parameter(name_of(d, c.gravity_parameter));
  out->set_link_mass_kg(c.link_mass_kg);
  out->set_link_central_inertia_kgm2(c.link_central_inertia_kgm2);
}

void write_tuning(const StartingTuning& t, pc::Tuning* out) {
  out->set_reference_inertia(t.reference_inertia);
  out->set_bandwidth_hz(t.bandwidth_hz);
  for (double g : t.adaptation_gain) out->add_adaptation_gain(g);
  // By field name, as read_tuning reads them (robot_file.cc).
  auto* l1 = out->mutable_l1();
  for (const auto& [name, v] : t.l1)
    if (const auto* field = l1->GetDescriptor()->FindFieldByName(name))
      l1->GetReflection()->SetDouble(l1, field, v);
  if (t.l1.empty()) out->clear_l1();
}

}  // namespace

pkm::config::Robot to_robot_spec(const RobotDescription& d) {
  pc::Robot r;
  r.set_name(d.name);
  for (Axis a : d.axes) r.add_axis(static_cast<pc::Axis>(static_cast<int>(a) + 1));
  r.set_platform(static_cast<pc::PlatformKind>(static_cast<int>(d.platform) + 1));
  r.set_plate_ratio_m(d.plate_ratio_m);
  for (int i = 0; i < d.home.size(); ++i) r.add_home(d.home[i]);
  for (const auto& c : d.chains) write_chain(d, c, r.add_chain());
  for (std::size_t i = 0; i < d.parameter_names.size(); ++i) {
    auto* p = r.add_parameter();
    p->set_name(d.parameter_names[i]);
    p->set_value(d.nominal_parameters[static_cast<Eigen::Index>(i)]);
  }
  r.set_platform_mass_parameter(name_of(d, d.platform_mass_parameter));
  r.set_platform_inertia_parameter(name_of(d, d.platform_inertia_parameter));
  set_vec(r.mutable_gravity_mps2(), d.gravity_mps2);
  set_offsets(r.mutable_workspace()->mutable_min(), d.workspace_min);
  set_offsets(r.mutable_workspace()->mutable_max(), d.workspace_max);
  r.mutable_workspace()->set_max_condition_number(d.max_condition_number);
  r.mutable_workspace()->set_min_transmission(d.min_transmission);
  r.set_control_rate_hz(d.control_rate_hz);
  r.set_characteristic_length_m(d.characteristic_length_m);
  r.set_geometry_note(d.geometry_note);
  write_tuning(d.tuning, r.mutable_tuning());
  return r;
}

std::string to_robot_text(const RobotDescription& description) {
  // TextFormat prints doubles in their shortest exact form: the text reads back to the bit.
  google::protobuf::TextFormat::Printer printer;
  printer.SetUseUtf8StringEscaping(true);
  std::string text;
  printer.PrintToString(to_robot_spec(description), &text);
  return text;
}

}  // namespace pkm::robots
