#pragma once
// ParallelRobot: kinematics and the controllers' joint-space dynamic model of a PKM built from
// distance-constrained chains (|b_i(X) − a_i(q_i)| = L_i). All four thesis robots are instances
// (see catalogue.h); the formulas are written once here and verified by the tests.
//
// Real-time safety: every method marked RT allocates nothing and takes no lock (bounded Eigen
// types only). Methods that throw are for set-up and tools; their noexcept try_* twins return a
// GeometryStatus instead.
#include <array>
#include <span>
#include <string>
#include <string_view>

#include <stdexcept>

#include "pkm/robots/robot_description.h"
#include "pkm/types.h"

namespace pkm::robots {

/// Result of a geometric computation on the real-time path.
enum class [[nodiscard]] GeometryStatus{
    kOk,
    kWrongSize,      ///< a vector has the wrong number of entries for this robot
    kNotFinite,      ///< NaN or Inf in the input
    kUnreachable,    ///< a chain cannot close: |b − a(q)| = L has no solution
    kSingular,       ///< serial (u·a' ≈ 0) or parallel (Jm loses rank) singularity
    kNoConvergence,  ///< forward geometry: Newton did not converge
};
std::string_view to_string(GeometryStatus status) noexcept;

/// Everything kinematic about one instant, evaluated once and shared by the model functions.
struct Kinematics {
  PoseVector X, X_dot;      ///< pose and its rate (m, rad; m/s, rad/s)
  JointVector q, q_dot;     ///< actuated joints (rad or m) and rates
  InverseJacobian Jm;       ///< q̇ = Jm Ẋ [5.5]
  InverseJacobian Jm_dot;   ///< q̈ = Jm Ẍ + J̇m Ẋ [5.6]
  ForwardJacobian Jm_pinv;  ///< Jm⁺ = (JmᵀJm)⁻¹Jmᵀ (= Jm⁻¹ when n = m)
};

/// The thrown error of the set-up API: names the robot and the offending value.
class RobotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// ∂b/∂X of one attachment point, or ∂u/∂X of one link (3×m).
using PointJacobian = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxDof>;

class ParallelRobot {
 public:
  /// Validates the description (sizes, unit vectors, lengths, parameter indices, home pose
  /// reachable); throws RobotError naming what is wrong.
  explicit ParallelRobot(RobotDescription description);

  const RobotDescription& description() const { return description_; }
  const std::string& name() const { return description_.name; }
  int num_actuators() const { return n_; }  ///< n
  int num_dof() const { return m_; }        ///< m
  bool is_redundant() const { return n_ > m_; }
  int num_parameters() const { return static_cast<int>(description_.parameter_names.size()); }
  const PoseVector& home_pose() const { return description_.home; }
  ParameterVector nominal_parameters() const { return description_.nominal_parameters; }
  JointVector effort_limits() const;
  /// Index of `axis` in the pose vector, or −1 if the robot does not have it.
  int axis_index(Axis axis) const { return axis_index_[static_cast<int>(axis)]; }

  /// The robot's pose for a point given in full (x, y, z, α) offsets from home (trajectories are
  /// written that way). Axes the robot lacks are dropped; they must be zero (else RobotError).
  PoseVector pose_from_offset(const Xyza& offset) const;
  /// The inverse: the (x, y, z, α) offsets from home of a pose of this robot (axes it lacks: 0).
  Xyza offset_from_pose(const PoseVector& X) const noexcept;

  // --- geometry -----------------------------------------------------------------------------
  /// RT. Inverse geometric model q = IK(X), closed form per chain.
  GeometryStatus try_inverse_geometry(const PoseVector& X, JointVector& q) const noexcept;
  /// Throws RobotError naming the robot, the pose and the chain when X is unreachable/singular.
  JointVector inverse_geometry(const PoseVector& X) const;

  /// RT. Forward geometric model by Newton on IK from `guess` (e.g. the previous pose):
  /// converged when the joint residual is below 1e-12 (rad or m); at most 50 iterations.
  GeometryStatus try_forward_geometry(const JointVector& q, const PoseVector& guess,
                                      PoseVector& X) const noexcept;
  PoseVector forward_geometry(const JointVector& q, const PoseVector& guess) const;
  PoseVector forward_geometry(const JointVector& q) const {
    return forward_geometry(q, home_pose());
  }

  /// RT. Jm(X) (n×m) and J̇m(X, Ẋ).
  GeometryStatus try_inverse_jacobian(const PoseVector& X, InverseJacobian& Jm) const noexcept;
  GeometryStatus try_inverse_jacobian_rate(const PoseVector& X, const PoseVector& X_dot,
                                           InverseJacobian& Jm_dot) const noexcept;
  InverseJacobian inverse_jacobian(const PoseVector& X) const;
  InverseJacobian inverse_jacobian_rate(const PoseVector& X, const PoseVector& X_dot) const;

  /// RT. Kinematics at a known pose and rate (desired trajectory, simulated plant).
  struct ChainTerms;
  using ChainTermsArray = std::array<ChainTerms, kMaxActuators>;
  /// `terms` (optional) receives each chain's ChainTerms from the same pass (the plant needs
  /// them); `with_pseudo_inverse` = false leaves k.Jm_pinv untouched (saves a factorisation).
  GeometryStatus try_kinematics_from_pose(const PoseVector& X, const PoseVector& X_dot,
                                          Kinematics& k, ChainTermsArray* terms = nullptr,
                                          bool with_pseudo_inverse = true) const noexcept;
  /// RT. Kinematics from measured joints: X by forward geometry from `guess`, Ẋ = Jm⁺ q̇ (the
  /// least-squares rate when a redundant robot's measured q̇ is slightly inconsistent).
  GeometryStatus try_kinematics_from_joints(const JointVector& q, const JointVector& q_dot,
                                            const PoseVector& guess, Kinematics& k) const noexcept;
  Kinematics kinematics_from_pose(const PoseVector& X, const PoseVector& X_dot) const;

  /// Conditioning figures at a pose (set-up/analysis, not RT).
  struct Conditioning {
    double condition_number = 0;    ///< κ(Jm·diag(1,…,1/ℓ)), rotations scaled by ℓ
    double min_transmission = 0;    ///< min over chains of |u·a'|/(|u||a'|) (1 best, 0 singular)
    double min_closure_margin = 0;  ///< min over chains of 1 − |cos| of the IK closure angle
  };
  Conditioning conditioning(const PoseVector& X) const;

  // --- controllers' joint-space model (spec §2, hypotheses 1–4) ------------------------------
  /// RT. M(q), C(q, q̇), G(q) for parameters Φ:
  ///   M = Ia + Jm⁺ᵀ Mp Jm⁺, C = −Jm⁺ᵀ Mp Jm⁺ J̇m Jm⁺, G = Γga(q) + Jm⁺ᵀ Gp
  /// ([C.1–C.11] for Delta; the same shape gives [C.12–C.18], [C.19–C.24] with the corrected
  /// Jm⁺ and, for ARROW, the minimal-norm solution of [C.25–C.29]). Mp = diag(m_p…, I_p).
  /// For a redundant robot any Γ with Jmᵀ Γ = Jmᵀ (M q̈ + C q̇ + G) produces the same motion;
  /// this one has no internal-force component (R Γ = Γ).
  void joint_space_model(const Kinematics& k, const ParameterVector& phi, JointMatrix& M,
                         JointMatrix& C, JointVector& G) const noexcept;
  /// RT. Inverse dynamics Γ = M q̈ + C q̇ + G, evaluated without forming M and C.
  void inverse_dynamics(const Kinematics& k, const JointVector& q_ddot, const ParameterVector& phi,
                        JointVector& effort) const noexcept;
  /// RT. Regressor [2.4]: Y(q, q̇, q̈) Φ = M q̈ + C q̇ + G. Columns follow parameter_names.
  void regressor(const Kinematics& k, const JointVector& q_ddot, Regressor& Y) const noexcept;

  /// RT. Internal-force projector R = (Jm⁺)ᵀ Jmᵀ [4.47] (identity when n = m).
  void internal_force_projector(const Kinematics& k, JointMatrix& R) const noexcept;

  // --- pieces the simulated plant needs (same geometry, no hypotheses) -----------------------
  /// RT. Per-chain quantities at the current kinematics.
  struct ChainTerms {
    Eigen::Vector3d link;          ///< u = b − a (m)
    PointJacobian link_jacobian;   ///< ∂u/∂X
    Eigen::Vector3d link_bias;     ///< J̇_u Ẋ, so ü = J_u Ẍ + J̇_u Ẋ
    Eigen::Vector3d unit_tangent;  ///< ∂a/∂q normalised: rotary a'/r, linear the rail direction
    Eigen::Vector3d proximal_offset;  ///< rotary (a − origin)/r, linear q·e (for potential energy)
  };
  /// RT. ∂a_i/∂q normalised (rotary a'/r, linear the rail direction) at joint value q.
  Eigen::Vector3d unit_tangent(int chain, double q) const noexcept;
  /// RT. Platform position (x, y, z) with the axes the robot lacks at 0.
  Eigen::Vector3d platform_position(const PoseVector& X) const noexcept;

 private:
  /// Closed-form IK of chain i; `closure_margin` gets 1 − |cos| of the closure angle (rotary) or
  /// √disc / L (linear): 0 at the edge of the chain's reach.
  GeometryStatus solve_chain(int i, const Eigen::Vector3d& b, double& q, double& closure_margin,
                             double* cos_q = nullptr, double* sin_q = nullptr) const noexcept;
  /// b_i(X) alone (no Jacobians).
  Eigen::Vector3d attachment_point(int i, const PoseVector& X) const noexcept;
  /// One chain closed at X: IK, the points, and its rows of Jm (and of J̇m when X_dot is given).
  struct ChainClosure {
    double q = 0, closure_margin = 0, den = 0, transmission = 0;
    Eigen::Vector3d b, a, a_d, a_dd, u;
    PointJacobian J_b, J_b_dot;
    Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, kMaxDof> Jm_row, Jm_dot_row;
  };
  GeometryStatus close_chain(int i, const PoseVector& X, const PoseVector* X_dot,
                             ChainClosure& c) const noexcept;
  void fill_chain_terms(int i, const ChainClosure& c, const PoseVector& X_dot, double q_dot,
                        ChainTerms& out) const noexcept;
  /// IK and Jm at X in one pass over the chains.
  GeometryStatus closure_pass(const PoseVector& X, JointVector& q,
                              InverseJacobian& Jm) const noexcept;
  /// Gauss–Newton FK; also returns Jm⁺ at the converged pose.
  GeometryStatus newton_forward_geometry(const JointVector& q, const PoseVector& guess,
                                         PoseVector& X, ForwardJacobian& pinv) const noexcept;
  /// b_i(X), ∂b_i/∂X and d/dt(∂b_i/∂X) (the last only when X_dot is given).
  void attachment(int i, const PoseVector& X, const PoseVector* X_dot, Eigen::Vector3d& b,
                  PointJacobian& J_b, PointJacobian& J_b_dot) const noexcept;
  /// a_i(q) and its first two derivatives with respect to q (cq, sq = cos q, sin q: rotary only).
  void proximal(int i, double q, double cq, double sq, Eigen::Vector3d& a, Eigen::Vector3d& a_d,
                Eigen::Vector3d& a_dd) const noexcept;
  bool size_ok(const PoseVector& X) const noexcept { return X.size() == m_; }

  RobotDescription description_;
  int n_ = 0;
  int m_ = 0;
  std::array<int, 4> axis_index_{-1, -1, -1, -1};
  PointJacobian translation_jacobian_;  // ∂P/∂X (3×m), constant
};

}  // namespace pkm::robots
