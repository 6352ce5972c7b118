#include "pkm/robots/plant_dynamics.h"

#include <cmath>

#include <Eigen/Cholesky>

namespace pkm::robots {

PlantDynamics::PlantDynamics(ParallelRobot robot, ParameterVector parameters, PlantRealism realism)
    : robot_(std::move(robot)), parameters_(std::move(parameters)), realism_(std::move(realism)) {
  const int n = robot_.num_actuators();
  auto check = [&](JointVector& v, const char* what) {
    if (v.size() == 0) v = JointVector::Zero(n);
    if (v.size() != n)
      throw RobotError(robot_.name() + ": " + what + " has " + std::to_string(v.size()) +
                       " entries, expected " + std::to_string(n));
    if (!v.allFinite() || (v.array() < 0).any())
      throw RobotError(robot_.name() + ": " + what + " must be finite and ≥ 0");
  };
  check(realism_.viscous_friction, "viscous friction");
  check(realism_.coulomb_friction, "Coulomb friction");
  if (parameters_.size() != robot_.num_parameters())
    throw RobotError(robot_.name() + ": plant parameters have " +
                     std::to_string(parameters_.size()) + " entries, expected " +
                     std::to_string(robot_.num_parameters()));
  if (!(realism_.coulomb_smoothing_velocity > 0))
    throw RobotError(robot_.name() + ": Coulomb smoothing velocity must be > 0");
}

void PlantDynamics::set_payload(double mass_kg, double inertia_kgm2) noexcept {
  realism_.payload_mass_kg = mass_kg;
  realism_.payload_inertia_kgm2 = inertia_kgm2;
}

void PlantDynamics::friction(const JointVector& q_dot, JointVector& out) const noexcept {
  out = realism_.viscous_friction.cwiseProduct(q_dot);
  for (int i = 0; i < q_dot.size(); ++i)
    out[i] +=
        realism_.coulomb_friction[i] * std::tanh(q_dot[i] / realism_.coulomb_smoothing_velocity);
}

void PlantDynamics::task_space_terms(const Kinematics& k, PoseMatrix& M_X,
                                     PoseVector& bias) const noexcept {
  const auto& d = robot_.description();
  const int n = robot_.num_actuators(), m = robot_.num_dof();
  const Eigen::Vector3d& g = d.gravity_mps2;
  const double platform_mass = parameters_[d.platform_mass_parameter] + realism_.payload_mass_kg;
  // Actuator side: Jmᵀ Ia Jm and Jmᵀ Ia J̇m Ẋ.
  JointVector Ia(n), gravity_effort(n);
  ParallelRobot::ChainTerms t;
  for (int i = 0; i < n; ++i) {
    const auto& c = d.chains[i];
    Ia[i] = parameters_[c.inertia_parameter];
    const double gamma = c.gravity_parameter >= 0 ? parameters_[c.gravity_parameter] : 0.0;
    robot_.chain_terms(k, i, t);
    gravity_effort[i] = -gamma * g.dot(t.unit_tangent);  // ∂V_i/∂q_i
    if (realism_.link_inertia && c.link_mass_kg > 0) {
      const double L = c.link_length_m;
      const double w = (c.link_central_inertia_kgm2 - c.link_mass_kg * L * L / 4.0) / (L * L);
      M_X.noalias() += w * t.link_jacobian.transpose() * t.link_jacobian;
      bias.noalias() += w * t.link_jacobian.transpose() * t.link_bias;
    }
  }
  M_X.noalias() += k.Jm.transpose() * Ia.asDiagonal() * k.Jm;
  bias.noalias() += k.Jm.transpose() * (Ia.cwiseProduct(k.Jm_dot * k.X_dot) + gravity_effort);
  // Platform: constant diagonal Mp (the attachment masses are placed symmetrically, so the
  // lumped platform has no translation–rotation coupling) and its weight.
  for (int j = 0; j < m; ++j) {
    const Axis axis = d.axes[j];
    if (axis == Axis::kAlpha) {
      M_X(j, j) += parameters_[d.platform_inertia_parameter] + realism_.payload_inertia_kgm2;
    } else {
      M_X(j, j) += platform_mass;
      bias[j] -= platform_mass * g[static_cast<int>(axis)];
    }
  }
}

GeometryStatus PlantDynamics::acceleration(const PlantState& state, const JointVector& effort,
                                           PoseVector& X_ddot, Kinematics* k_out) const noexcept {
  Kinematics local;
  Kinematics& k = k_out ? *k_out : local;
  if (effort.size() != robot_.num_actuators()) return GeometryStatus::kWrongSize;
  if (!effort.allFinite()) return GeometryStatus::kNotFinite;
  if (auto s = robot_.try_kinematics_from_pose(state.X, state.X_dot, k); s != GeometryStatus::kOk)
    return s;
  const int m = robot_.num_dof();
  PoseMatrix M_X = PoseMatrix::Zero(m, m);
  PoseVector bias = PoseVector::Zero(m);
  task_space_terms(k, M_X, bias);
  JointVector net;
  friction(k.q_dot, net);
  net = effort - net;
  const Eigen::LLT<PoseMatrix> llt(M_X);
  if (llt.info() != Eigen::Success) return GeometryStatus::kSingular;
  X_ddot = llt.solve(k.Jm.transpose() * net - bias);
  return GeometryStatus::kOk;
}

GeometryStatus PlantDynamics::step(PlantState& state, const JointVector& effort,
                                   double dt) const noexcept {
  PoseVector a1, a2, a3, a4;
  PlantState s = state;
  if (auto r = acceleration(s, effort, a1); r != GeometryStatus::kOk) return r;
  const PoseVector v1 = state.X_dot;
  s.X = state.X + 0.5 * dt * v1;
  s.X_dot = state.X_dot + 0.5 * dt * a1;
  const PoseVector v2 = s.X_dot;
  if (auto r = acceleration(s, effort, a2); r != GeometryStatus::kOk) return r;
  s.X = state.X + 0.5 * dt * v2;
  s.X_dot = state.X_dot + 0.5 * dt * a2;
  const PoseVector v3 = s.X_dot;
  if (auto r = acceleration(s, effort, a3); r != GeometryStatus::kOk) return r;
  s.X = state.X + dt * v3;
  s.X_dot = state.X_dot + dt * a3;
  const PoseVector v4 = s.X_dot;
  if (auto r = acceleration(s, effort, a4); r != GeometryStatus::kOk) return r;
  state.X += dt / 6.0 * (v1 + 2.0 * v2 + 2.0 * v3 + v4);
  state.X_dot += dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
  return GeometryStatus::kOk;
}

double PlantDynamics::kinetic_energy(const PlantState& state) const {
  const Kinematics k = robot_.kinematics_from_pose(state.X, state.X_dot);
  const int m = robot_.num_dof();
  PoseMatrix M_X = PoseMatrix::Zero(m, m);
  PoseVector bias = PoseVector::Zero(m);
  task_space_terms(k, M_X, bias);
  return 0.5 * state.X_dot.dot(M_X * state.X_dot);
}

double PlantDynamics::potential_energy(const PlantState& state) const {
  const auto& d = robot_.description();
  const Kinematics k = robot_.kinematics_from_pose(state.X, state.X_dot);
  const Eigen::Vector3d& g = d.gravity_mps2;
  double V = -(parameters_[d.platform_mass_parameter] + realism_.payload_mass_kg) *
             g.dot(robot_.platform_position(state.X));
  ParallelRobot::ChainTerms t;
  for (int i = 0; i < robot_.num_actuators(); ++i) {
    const auto& c = d.chains[i];
    if (c.gravity_parameter < 0) continue;
    robot_.chain_terms(k, i, t);
    V -= parameters_[c.gravity_parameter] * g.dot(t.proximal_offset);
  }
  return V;
}

}  // namespace pkm::robots
