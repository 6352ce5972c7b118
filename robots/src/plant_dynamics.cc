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

void PlantDynamics::task_space_terms(const PlantEvaluation& at, PoseMatrix& M_X,
                                     PoseVector& bias) const noexcept {
  const Kinematics& k = at.k;
  const auto& d = robot_.description();
  const int n = robot_.num_actuators(), m = robot_.num_dof();
  const Eigen::Vector3d& g = d.gravity_mps2;
  const double platform_mass = parameters_[d.platform_mass_parameter] + realism_.payload_mass_kg;
  // Actuator side: Jmᵀ Ia Jm and Jmᵀ Ia J̇m Ẋ.
  JointVector Ia(n), gravity_effort(n);
  for (int i = 0; i < n; ++i) {
    const auto& c = d.chains[i];
    const auto& t = at.terms[i];
    Ia[i] = parameters_[c.inertia_parameter];
    const double gamma = c.gravity_parameter >= 0 ? parameters_[c.gravity_parameter] : 0.0;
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

GeometryStatus PlantDynamics::evaluate(const PlantState& state, PlantEvaluation& out,
                                       bool with_pseudo_inverse) const noexcept {
  return robot_.try_kinematics_from_pose(state.X, state.X_dot, out.k, &out.terms,
                                         with_pseudo_inverse);
}

GeometryStatus PlantDynamics::acceleration(const PlantEvaluation& at, const JointVector& effort,
                                           PoseVector& X_ddot) const noexcept {
  const int m = robot_.num_dof();
  if (effort.size() != robot_.num_actuators()) return GeometryStatus::kWrongSize;
  if (!effort.allFinite()) return GeometryStatus::kNotFinite;
  PoseMatrix M_X = PoseMatrix::Zero(m, m);
  PoseVector bias = PoseVector::Zero(m);
  task_space_terms(at, M_X, bias);
  JointVector net;
  friction(at.k.q_dot, net);
  net = effort - net;
  const PoseVector rhs = at.k.Jm.transpose() * net - bias;
  // M_X is SPD; factorise on a fixed-size type (m ≤ 4: unrolled by Eigen).
  auto solve = [&](auto tag) {
    using Mat = decltype(tag);
    const Mat fixed_M = M_X;
    const Eigen::LLT<Mat> llt(fixed_M);
    if (llt.info() != Eigen::Success) return GeometryStatus::kSingular;
    X_ddot = llt.solve(Eigen::Matrix<double, Mat::RowsAtCompileTime, 1>(rhs));
    return GeometryStatus::kOk;
  };
  switch (m) {
    case 3:
      return solve(Eigen::Matrix3d());
    case 4:
      return solve(Eigen::Matrix4d());
    default: {
      const Eigen::LLT<PoseMatrix> llt(M_X);
      if (llt.info() != Eigen::Success) return GeometryStatus::kSingular;
      X_ddot = llt.solve(rhs);
      return GeometryStatus::kOk;
    }
  }
}

GeometryStatus PlantDynamics::acceleration(const PlantState& state, const JointVector& effort,
                                           PoseVector& X_ddot, Kinematics* k_out) const noexcept {
  PlantEvaluation at;
  if (effort.size() != robot_.num_actuators()) return GeometryStatus::kWrongSize;
  if (!effort.allFinite()) return GeometryStatus::kNotFinite;
  if (auto s = evaluate(state, at, k_out != nullptr); s != GeometryStatus::kOk) return s;
  if (k_out) *k_out = at.k;
  return acceleration(at, effort, X_ddot);
}

GeometryStatus PlantDynamics::step(PlantState& state, const JointVector& effort, double dt,
                                   const PlantEvaluation* at_state) const noexcept {
  if (effort.size() != robot_.num_actuators()) return GeometryStatus::kWrongSize;
  if (!effort.allFinite()) return GeometryStatus::kNotFinite;
  PoseVector a1, a2, a3, a4;
  PlantEvaluation at;
  if (!at_state) {
    if (auto r = evaluate(state, at); r != GeometryStatus::kOk) return r;
    at_state = &at;
  }
  if (auto r = acceleration(*at_state, effort, a1); r != GeometryStatus::kOk) return r;
  PlantState s;
  auto stage = [&](const PoseVector& X, const PoseVector& V, PoseVector& a) {
    s.X = X;
    s.X_dot = V;
    if (auto r = evaluate(s, at); r != GeometryStatus::kOk) return r;
    return acceleration(at, effort, a);
  };
  const PoseVector v1 = state.X_dot;
  const PoseVector v2 = state.X_dot + 0.5 * dt * a1;
  if (auto r = stage(state.X + 0.5 * dt * v1, v2, a2); r != GeometryStatus::kOk) return r;
  const PoseVector v3 = state.X_dot + 0.5 * dt * a2;
  if (auto r = stage(state.X + 0.5 * dt * v2, v3, a3); r != GeometryStatus::kOk) return r;
  const PoseVector v4 = state.X_dot + dt * a3;
  if (auto r = stage(state.X + dt * v3, v4, a4); r != GeometryStatus::kOk) return r;
  state.X += dt / 6.0 * (v1 + 2.0 * v2 + 2.0 * v3 + v4);
  state.X_dot += dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
  return GeometryStatus::kOk;
}

double PlantDynamics::kinetic_energy(const PlantState& state) const {
  PlantEvaluation at;
  if (evaluate(state, at) != GeometryStatus::kOk)
    throw RobotError(robot_.name() + ": kinetic energy at an invalid state");
  const int m = robot_.num_dof();
  PoseMatrix M_X = PoseMatrix::Zero(m, m);
  PoseVector bias = PoseVector::Zero(m);
  task_space_terms(at, M_X, bias);
  return 0.5 * state.X_dot.dot(M_X * state.X_dot);
}

double PlantDynamics::potential_energy(const PlantState& state) const {
  const auto& d = robot_.description();
  PlantEvaluation at;  // one closure pass gives every chain's proximal point
  if (evaluate(state, at) != GeometryStatus::kOk)
    throw RobotError(robot_.name() + ": potential energy at an invalid state");
  const Eigen::Vector3d& g = d.gravity_mps2;
  double V = -(parameters_[d.platform_mass_parameter] + realism_.payload_mass_kg) *
             g.dot(robot_.platform_position(state.X));
  for (int i = 0; i < robot_.num_actuators(); ++i) {
    const auto& c = d.chains[i];
    if (c.gravity_parameter >= 0)
      V -= parameters_[c.gravity_parameter] * g.dot(at.terms[i].proximal_offset);
  }
  return V;
}

}  // namespace pkm::robots
