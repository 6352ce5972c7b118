#pragma once
// The simulated plant's rigid-body dynamics: the robot as it really is, without the controllers'
// simplifying hypotheses (spec §2) when the realism switches are on. Integrated in task space
// (state X, Ẋ), so the closure constraints hold exactly at every step and q = IK(X).
//
// Model (Lagrange with the kinetic energy written as Σ w_k |ṗ_k|²/2 over holonomic points p_k(X),
// whence M_X Ẍ + Σ w_k J_kᵀ J̇_k Ẋ + ∂V/∂X = Jmᵀ(Γ − Γ_friction)):
//   M_X = Jmᵀ Ia Jm + Mp + Σ_i w_i J_uiᵀ J_ui,    w_i = (I_c,i − m_i L_i²/4) / L_i²
// where the last sum is the link-inertia switch: it replaces the two-point-mass link (central
// inertia m L²/4) with its real central inertia I_c. With every switch off, Jmᵀ(M q̈ + C q̇ + G)
// of ParallelRobot::joint_space_model equals the left-hand side exactly (tested).
#include "pkm/robots/parallel_robot.h"

namespace pkm::robots {

/// What the simulated plant has that the controllers' model does not. All off by default.
struct PlantRealism {
  /// Links (forearms, couplers, ARROW arms) with their real rotational inertia.
  bool link_inertia = false;
  /// Viscous joint friction per actuator (N·m·s/rad or N·s/m); empty = none.
  JointVector viscous_friction;
  /// Coulomb joint friction per actuator (N·m or N); empty = none. Smoothed as
  /// Fc·tanh(q̇/v_s) so the ODE stays Lipschitz for RK4; v_s below.
  JointVector coulomb_friction;
  double coulomb_smoothing_velocity = 0.05;  ///< v_s (rad/s or m/s)
  /// Payload rigidly carried by the platform: mass (kg) and inertia about the vertical (kg·m²).
  double payload_mass_kg = 0.0;
  double payload_inertia_kgm2 = 0.0;
};

struct PlantState {
  PoseVector X;      ///< pose (m, rad)
  PoseVector X_dot;  ///< rate (m/s, rad/s)
};

/// Everything the dynamics need at one state, from one pass over the chains.
struct PlantEvaluation {
  Kinematics k;  ///< q = IK(X), q̇ = Jm Ẋ, Jm, J̇m (Jm⁺ only if asked for)
  ParallelRobot::ChainTermsArray terms;
};

class PlantDynamics {
 public:
  /// `robot` carries the plant's (exact) geometry, `parameters` its true Φ. Throws RobotError if
  /// sizes disagree or a friction coefficient is negative.
  PlantDynamics(ParallelRobot robot, ParameterVector parameters, PlantRealism realism);

  const ParallelRobot& robot() const { return robot_; }
  const PlantRealism& realism() const { return realism_; }
  const ParameterVector& parameters() const { return parameters_; }

  /// RT. Changes the carried payload (a payload event during a run).
  void set_payload(double mass_kg, double inertia_kgm2) noexcept;

  /// RT. Ẍ for effort Γ at `state`; fills `k` (q = IK(X), q̇ = Jm Ẋ, Jm, J̇m) if given.
  GeometryStatus acceleration(const PlantState& state, const JointVector& effort,
                              PoseVector& X_ddot, Kinematics* k = nullptr) const noexcept;
  /// RT. The kinematics and chain terms at `state` (what a sensor reads, and RK4's first stage);
  /// Jm⁺ only on request (the dynamics do not need it).
  GeometryStatus evaluate(const PlantState& state, PlantEvaluation& out,
                          bool with_pseudo_inverse = false) const noexcept;
  /// RT. Ẍ from an evaluation.
  GeometryStatus acceleration(const PlantEvaluation& at, const JointVector& effort,
                              PoseVector& X_ddot) const noexcept;
  /// RT. One classical RK4 step of length dt with Γ held constant (zero-order hold, as a drive
  /// does). `at_state`, if given, must be evaluate(state) (saves the first stage's pass).
  /// On failure the state is left unchanged.
  GeometryStatus step(PlantState& state, const JointVector& effort, double dt,
                      const PlantEvaluation* at_state = nullptr) const noexcept;

  /// RT. Joint friction effort at joint rates q̇ (opposes the motion).
  void friction(const JointVector& q_dot, JointVector& out) const noexcept;

  /// Kinetic and potential energy (J), for the energy-balance tests.
  double kinetic_energy(const PlantState& state) const;
  double potential_energy(const PlantState& state) const;

 private:
  /// M_X and the bias h = Σ w J̇ Ẋ + ∂V/∂X at a kinematic state.
  void task_space_terms(const PlantEvaluation& at, PoseMatrix& M_X,
                        PoseVector& bias) const noexcept;

  ParallelRobot robot_;
  ParameterVector parameters_;
  PlantRealism realism_;
};

}  // namespace pkm::robots
