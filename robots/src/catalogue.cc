#include "pkm/robots/catalogue.h"

#include <cmath>
#include <string>

namespace pkm::robots {
namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Vector3d radial(double angle_rad) {
  return {std::cos(angle_rad), std::sin(angle_rad), 0.0};
}

ParameterVector params(std::initializer_list<double> values) {
  ParameterVector p(static_cast<Eigen::Index>(values.size()));
  int i = 0;
  for (double v : values) p[i++] = v;
  return p;
}

PoseVector pose(std::initializer_list<double> values) {
  PoseVector p(static_cast<Eigen::Index>(values.size()));
  int i = 0;
  for (double v : values) p[i++] = v;
  return p;
}

// A rotary chain of the Delta family: pivot on a base circle of radius R at angle θ, arm turning
// in the vertical plane through the axis (q = 0 horizontal outward, q > 0 downward).
ChainDescription delta_chain(double theta, double base_radius, double arm, double link,
                             double plate_radius) {
  ChainDescription c;
  c.kind = ActuatorKind::kRotary;
  c.origin_m = base_radius * radial(theta);
  c.u = radial(theta);
  c.w = -Eigen::Vector3d::UnitZ();
  c.arm_length_m = arm;
  c.link_length_m = link;
  c.attachment_m = plate_radius * radial(theta);
  c.branch = -1;  // elbow out: the arm points outward and down
  return c;
}

}  // namespace

RobotDescription delta_description() {
  // Table 5.1. Chosen: base radius 0.20 m, plate radius 0.045 m, home (0, 0, −0.42) m.
  constexpr double arm = 0.240, forearm = 0.480, base_r = 0.20, plate_r = 0.045;
  constexpr double I_actuator = 1.82e-3, m_arm = 0.22, m_forearm = 0.084, m_plate = 0.305;
  // Two-point-mass lumping (spec §2, hypothesis 2): rear arm a uniform rod about its end
  // (m L²/3, centre of mass at L/2), half of the forearm pair at the elbow, half on the plate.
  const double Ia = I_actuator + m_arm * arm * arm / 3.0 + 0.5 * m_forearm * arm * arm;
  const double gamma = m_arm * arm / 2.0 + 0.5 * m_forearm * arm;
  const double mtp = m_plate + 3 * 0.5 * m_forearm;
  RobotDescription d;
  d.name = "delta";
  d.axes = {Axis::kX, Axis::kY, Axis::kZ};
  d.platform = PlatformKind::kTranslating;
  d.home = pose({0.0, 0.0, -0.42});
  for (int i = 0; i < 3; ++i) {
    ChainDescription c = delta_chain(i * 120.0 * kDeg, base_r, arm, forearm, plate_r);
    c.effort_limit = 20.0;
    c.inertia_parameter = 1;
    c.gravity_parameter = 2;
    c.link_mass_kg = m_forearm;  // the forearm pair moves as one rod (its offsets do not turn)
    c.link_central_inertia_kgm2 = m_forearm * forearm * forearm / 12.0;
    d.chains.push_back(c);
  }
  d.parameter_names = {"plate_mass_kg", "arm_inertia_kgm2", "arm_gravity_moment_kgm"};
  d.nominal_parameters = params({mtp, Ia, gamma});
  d.platform_mass_parameter = 0;
  // Pick-and-place spans x, y ∈ [−50, 50] mm, z ∈ [0, 20] mm above the pick level (§5.2).
  d.workspace_min << -0.07, -0.07, -0.02, 0.0;
  d.workspace_max << 0.07, 0.07, 0.04, 0.0;
  d.control_rate_hz = 1000.0;
  d.characteristic_length_m = 0.1;
  d.geometry_note =
      "base radius 0.20 m, plate radius 0.045 m, actuators at 0/120/240°, q = 0 arm horizontal "
      "outward, q > 0 down; home (0, 0, −0.42) m; forearm pair as one uniform rod";
  return d;
}

RobotDescription veloce_description() {
  // Table 5.2. Chosen: base radius 0.20 m, actuators at 45/135/225/315°, sub-plate attachment
  // radius 0.08 m, rack-and-pinion ratio ρ = 0.06 m per rad, tool inertia 2e-3 kg·m².
  constexpr double arm = 0.20, forearm = 0.53, base_r = 0.20, plate_r = 0.08, rho = 0.06;
  constexpr double I_actuator = 0.0041, m_arm = 0.541, m_forearm = 0.08, m_plate = 0.999;
  constexpr double I_tool = 2e-3;
  const double Ia = I_actuator + m_arm * arm * arm / 3.0 + 0.5 * m_forearm * arm * arm;
  const double gamma = m_arm * arm / 2.0 + 0.5 * m_forearm * arm;
  const double mtp = m_plate + 4 * 0.5 * m_forearm;
  // Each sub-plate (half the plate mass and two forearm halves) slides ±ρα/2: kinetic energy
  // ½ mtp |ṗ|² + ½ (I_tool + mtp ρ²/4) α̇².
  const double I_rot = I_tool + mtp * rho * rho / 4.0;
  RobotDescription d;
  d.name = "veloce";
  d.axes = {Axis::kX, Axis::kY, Axis::kZ, Axis::kAlpha};
  d.platform = PlatformKind::kArticulatedPlate;
  d.plate_ratio_m = rho;
  d.home = pose({0.0, 0.0, -0.45, 0.0});
  const double angles[4] = {45.0, 135.0, 225.0, 315.0};
  for (int i = 0; i < 4; ++i) {
    ChainDescription c = delta_chain(angles[i] * kDeg, base_r, arm, forearm, plate_r);
    // Chains 1, 4 (x > 0) hold sub-plate B, chains 2, 3 (x < 0) sub-plate A.
    c.plate_slide = (i == 0 || i == 3) ? +0.5 : -0.5;
    c.effort_limit = 127.0;
    c.inertia_parameter = 2;
    c.gravity_parameter = 3;
    c.link_mass_kg = m_forearm;
    c.link_central_inertia_kgm2 = m_forearm * forearm * forearm / 12.0;
    d.chains.push_back(c);
  }
  d.parameter_names = {"plate_mass_kg", "plate_inertia_kgm2", "arm_inertia_kgm2",
                       "arm_gravity_moment_kgm"};
  d.nominal_parameters = params({mtp, I_rot, Ia, gamma});
  d.platform_mass_parameter = 0;
  d.platform_inertia_parameter = 1;
  // D.3 spans x, y ∈ ±150 mm, z ∈ [−100, 50] mm, α ∈ ±30°.
  d.workspace_min << -0.17, -0.17, -0.12, -35.0 * kDeg;
  d.workspace_max << 0.17, 0.17, 0.07, 35.0 * kDeg;
  d.control_rate_hz = 10000.0;
  d.characteristic_length_m = rho / 2.0;
  d.geometry_note =
      "base radius 0.20 m, plate attachment radius 0.08 m, actuators at 45/135/225/315°; "
      "articulated plate: two sub-plates sliding along y, rack-and-pinion α = slide/0.06 m; "
      "tool inertia 2e-3 kg·m²; home (0, 0, −0.45) m";
  return d;
}

RobotDescription dual_v_description() {
  // Table 5.3. Planar (horizontal) 4-chain robot; chains 1, 2 join the platform's left end C1,
  // chains 3, 4 its right end C2 (platform length 0.22 m between C1 and C2).
  constexpr double crank = 0.28, coupler = 0.28, half_platform = 0.11;
  constexpr double m_coupler = 0.606, I_coupler = 0.00642, I_crank = 0.01297;
  constexpr double I_counter = 0.02685, I_actuator = 0.0041, m_platform = 0.899;
  // The extracted platform inertia 0.22 kg·m² is implausible for 0.899 kg over 0.22 m (a
  // uniform bar gives 3.6e-3): we read it as 0.22e-2 kg·m².
  constexpr double I_platform = 0.22e-2;
  // Crank, counter-mass (its inertia about the actuator axis) and half the coupler at the elbow.
  const double Ia = I_actuator + I_crank + I_counter + 0.5 * m_coupler * crank * crank;
  const double m_tp = m_platform + 4 * 0.5 * m_coupler;
  const double I_tp = I_platform + 4 * 0.5 * m_coupler * half_platform * half_platform;
  RobotDescription d;
  d.name = "dual_v";
  d.axes = {Axis::kX, Axis::kY, Axis::kAlpha};
  d.platform = PlatformKind::kRigidRotating;
  d.home = pose({0.0, 0.34, 0.0});
  const double pivots_x[4] = {-0.27, -0.03, 0.03, 0.27};
  const int branches[4] = {-1, +1, -1, +1};
  for (int i = 0; i < 4; ++i) {
    ChainDescription c;
    c.kind = ActuatorKind::kRotary;
    c.origin_m = {pivots_x[i], 0.0, 0.0};
    c.u = Eigen::Vector3d::UnitX();
    c.w = Eigen::Vector3d::UnitY();
    c.arm_length_m = crank;
    c.link_length_m = coupler;
    c.attachment_m = {i < 2 ? -half_platform : half_platform, 0.0, 0.0};
    c.branch = branches[i];
    c.joint_min = -M_PI / 2;  // cranks 2 and 4 work near π: keep their range continuous there
    c.joint_max = 3 * M_PI / 2;
    c.effort_limit = 127.0;
    c.inertia_parameter = 2;
    c.link_mass_kg = m_coupler;
    c.link_central_inertia_kgm2 = I_coupler;
    d.chains.push_back(c);
  }
  d.parameter_names = {"platform_mass_kg", "platform_inertia_kgm2", "crank_inertia_kgm2"};
  d.nominal_parameters = params({m_tp, I_tp, Ia});
  d.platform_mass_parameter = 0;
  d.platform_inertia_parameter = 1;
  d.gravity_mps2 = Eigen::Vector3d::Zero();  // horizontal plane
  // D.1/D.2 span x ∈ ±40 mm, y ∈ ±100 mm, α ∈ ±15°.
  d.workspace_min << -0.05, -0.11, 0.0, -17.0 * kDeg;
  d.workspace_max << 0.05, 0.11, 0.0, 17.0 * kDeg;
  d.control_rate_hz = 10000.0;
  d.characteristic_length_m = half_platform;
  d.geometry_note =
      "base pivots at x = −0.27, −0.03, 0.03, 0.27 m (y = 0); chains 1–2 join C1 = P + R(α)(−0.11, "
      "0), "
      "chains 3–4 join C2 = P + R(α)(0.11, 0); elbows outward; home (0, 0.34 m, 0); platform "
      "inertia read as 0.22e-2 kg·m²; counter-mass inertia 0.02685 kg·m² per crank";
  return d;
}

RobotDescription arrow_description() {
  // Table 5.4. Six carts on rails parallel to x. Group 1 (chains 1–3) stands at x < platform,
  // group 2 (chains 4–6) at x > platform. Simple arms (1, 2, 5, 6) ride rails at y = ±0.45 m,
  // z = 0; the parallelograms (3, 4) ride a middle rail at y = 0, z = −0.25 m.
  constexpr double L_simple = 0.96, L_par = 0.61;
  constexpr double m_cart_s = 11.1, m_cart_p = 11.34, lin_s = 1.744, lin_p = 3.488;
  constexpr double m_platform = 10.2, I_platform = 0.414;
  const double m_arm_s = lin_s * L_simple, m_arm_p = lin_p * L_par;  // parallelogram: both bars
  const double Ia_s = m_cart_s + 0.5 * m_arm_s, Ia_p = m_cart_p + 0.5 * m_arm_p;
  struct Layout {
    double rail_y, rail_z, cx, cy;
    int group;
    bool parallelogram;
  };
  constexpr double a = 0.12, w = 0.10, a_p = 0.08;
  const Layout layout[6] = {{+0.45, 0.0, -a, +w, 1, false},   {-0.45, 0.0, -a, -w, 1, false},
                            {0.0, -0.25, -a_p, 0.0, 1, true}, {0.0, -0.25, +a_p, 0.0, 2, true},
                            {-0.45, 0.0, +a, -w, 2, false},   {+0.45, 0.0, +a, +w, 2, false}};
  double I_tp = I_platform;
  for (const auto& l : layout)
    I_tp += 0.5 * (l.parallelogram ? m_arm_p : m_arm_s) * (l.cx * l.cx + l.cy * l.cy);
  const double m_tp = m_platform + 4 * 0.5 * m_arm_s + 2 * 0.5 * m_arm_p;
  RobotDescription d;
  d.name = "arrow";
  d.axes = {Axis::kX, Axis::kY, Axis::kZ, Axis::kAlpha};
  d.platform = PlatformKind::kRigidRotating;
  d.home = pose({0.0, 0.0, -0.45, 0.0});
  for (const auto& l : layout) {
    ChainDescription c;
    c.kind = ActuatorKind::kLinear;
    c.origin_m = {0.0, l.rail_y, l.rail_z};
    c.u = Eigen::Vector3d::UnitX();
    c.link_length_m = l.parallelogram ? L_par : L_simple;
    c.attachment_m = {l.cx, l.cy, 0.0};
    c.branch = l.group == 1 ? -1 : +1;  // group 1 carts behind the platform, group 2 ahead
    c.effort_limit = 2500.0;
    c.joint_min = -1.4;  // rail stroke (m), chosen: ±1.4 m around the rail origin
    c.joint_max = 1.4;
    c.inertia_parameter = l.parallelogram ? 1 : 0;
    c.link_mass_kg = l.parallelogram ? m_arm_p : m_arm_s;
    c.link_central_inertia_kgm2 = c.link_mass_kg * c.link_length_m * c.link_length_m / 12.0;
    d.chains.push_back(c);
  }
  d.parameter_names = {"simple_cart_mass_kg", "parallelogram_cart_mass_kg", "platform_mass_kg",
                       "platform_inertia_kgm2"};
  d.nominal_parameters = params({Ia_s, Ia_p, m_tp, I_tp});
  d.platform_mass_parameter = 2;
  d.platform_inertia_parameter = 3;
  // D.4 spans x ∈ ±200 mm, y ∈ ±100 mm, z ∈ [−150, 50] mm, α ∈ ±45°.
  d.workspace_min << -0.22, -0.12, -0.17, -50.0 * kDeg;
  d.workspace_max << 0.22, 0.12, 0.07, 50.0 * kDeg;
  d.control_rate_hz = 5000.0;
  d.characteristic_length_m = 0.12;
  d.geometry_note =
      "rails ∥ x: simple arms at (y, z) = (±0.45, 0) m, parallelograms at (0, −0.25) m; "
      "attachments (∓0.12, ±0.10) m (simple) and (∓0.08, 0) m (parallelogram); chains 1–3 "
      "behind the platform, 4–6 ahead; home (0, 0, −0.55 m, 0)";
  return d;
}

bool same_geometry(const RobotDescription& a, const RobotDescription& b) {
  if (a.axes != b.axes || a.platform != b.platform || a.plate_ratio_m != b.plate_ratio_m ||
      a.home != b.home || a.chains.size() != b.chains.size())
    return false;
  for (std::size_t i = 0; i < a.chains.size(); ++i) {
    const auto &x = a.chains[i], &y = b.chains[i];
    if (x.kind != y.kind || x.origin_m != y.origin_m || x.u != y.u || x.w != y.w ||
        x.arm_length_m != y.arm_length_m || x.link_length_m != y.link_length_m ||
        x.attachment_m != y.attachment_m || x.plate_slide != y.plate_slide ||
        x.branch != y.branch || x.joint_min != y.joint_min || x.joint_max != y.joint_max)
      return false;
  }
  return true;
}

std::vector<std::string_view> robot_names() {
  return {"delta", "veloce", "dual_v", "arrow"};
}

RobotDescription robot_description(std::string_view name) {
  if (name == "delta") return delta_description();
  if (name == "veloce") return veloce_description();
  if (name == "dual_v") return dual_v_description();
  if (name == "arrow") return arrow_description();
  std::string valid;
  for (auto n : robot_names()) valid += (valid.empty() ? "" : ", ") + std::string(n);
  throw RobotError("unknown robot '" + std::string(name) + "'; valid robots: " + valid);
}

ParallelRobot make_robot(std::string_view name) {
  return ParallelRobot(robot_description(name));
}

}  // namespace pkm::robots
