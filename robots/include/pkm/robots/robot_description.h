#pragma once
// Plain data that describes one parallel robot: its chains, platform, dynamic parameters and
// limits. ParallelRobot (parallel_robot.h) turns a description into kinematics and dynamics;
// catalogue.h holds the four robots of the thesis. A perturbed copy of a description is how the
// simulated plant gets an "exact" geometry that differs from the controller's nominal one.
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "pkm/types.h"

namespace pkm::robots {

/// A platform coordinate. A robot's pose X lists the axes it has, in this order.
enum class Axis { kX, kY, kZ, kAlpha };

enum class ActuatorKind {
  kRotary,  ///< q in rad, effort in N·m
  kLinear,  ///< q in m, effort in N
};

/// How platform attachment points move with the pose.
enum class PlatformKind {
  /// Rigid platform that only translates (Delta): b_i = P + c_i.
  kTranslating,
  /// Rigid platform that translates and turns by α about the vertical (Dual-V, ARROW):
  /// b_i = P + Rz(α) c_i.
  kRigidRotating,
  /// Articulated plate (VELOCE, Par4 family; our choice of mechanism): two sub-plates, each kept
  /// at constant orientation by its two parallelogram chains, slide against each other along y;
  /// a rack-and-pinion turns their relative slide d into the tool rotation α = d / ρ.
  /// b_i = P + c_i + s_i ρ α e_y with s_i = ±1/2.
  kArticulatedPlate,
};

/// One kinematic chain: actuator → proximal (elbow/cart) point a(q) → link of fixed length L →
/// platform attachment point b(X). The closure constraint is |b(X) − a(q)| = L.
struct ChainDescription {
  ActuatorKind kind = ActuatorKind::kRotary;
  /// Rotary: the pivot. Linear: the rail point where q = 0. Base frame W, m.
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();
  /// Rotary: unit direction of the arm at q = 0. Linear: unit rail direction.
  Eigen::Vector3d u = Eigen::Vector3d::UnitX();
  /// Rotary: unit direction of the arm at q = +π/2 (⊥ u). Unused for linear actuators.
  Eigen::Vector3d w = Eigen::Vector3d::UnitY();
  /// Rotary: pivot-to-elbow length r, so a(q) = origin + r (cos q u + sin q w). Linear: unused.
  double arm_length_m = 0.0;
  /// Elbow-to-platform link length L (forearm, coupler, arm), m.
  double link_length_m = 0.0;
  /// Attachment point c_i in the platform frame at α = 0, m.
  Eigen::Vector3d attachment_m = Eigen::Vector3d::Zero();
  /// Articulated plate only: s_i (±1/2), the sub-plate's share of the relative slide.
  double plate_slide = 0.0;
  /// Which of the two closed-form IK solutions this chain is assembled in (+1 or −1).
  int branch = +1;
  /// Actuator range (rad or m): a pose whose closure needs q outside it is unreachable. Rotary
  /// joints default to the whole turn; linear ones must state their stroke.
  double joint_min = -M_PI;
  double joint_max = M_PI;
  /// Actuator effort limit (N·m or N), from the thesis tables.
  double effort_limit = 0.0;
  /// Actuator velocity limit (rad/s or m/s); 0: not stated.
  double velocity_limit = 0.0;

  // --- control model (Φ indices; the model is linear in Φ) ---
  /// Index in Φ of this actuator's lumped inertia (kg·m² or kg): rotor + proximal body about the
  /// axis + half of the link mass at the elbow (hypothesis 2 of spec §2).
  int inertia_parameter = -1;
  /// Index in Φ of the gravity moment γ (kg·m rotary, kg linear), or −1 for none.
  int gravity_parameter = -1;

  // --- true plant only ---
  /// Whole link mass (kg) and its central inertia about an axis ⊥ the link (kg·m²). The control
  /// model splits the mass into two halves at the ends, which gives central inertia m L²/4; the
  /// plant's link-inertia switch replaces that with this value.
  double link_mass_kg = 0.0;
  double link_central_inertia_kgm2 = 0.0;
};

/// Where a law's starting gains come from (controllers/starting_gains.h). Zero or empty: derived
/// from the robot's own model there.
struct StartingTuning {
  double reference_inertia = 0.0;  ///< kg·m² or kg; 0: the largest diagonal entry of M at home
  double bandwidth_hz = 0.0;       ///< joint-space bandwidth ω/2π; 0: 15 Hz
  std::vector<double> adaptation_gain;  ///< per estimated entry; empty: 0.5 mass, 0.05 inertia
  /// The L1 laws' starting values by parameter name (am, lambda, z, xi, theta_max, sigma_max,
  /// filter_zeta); a name not listed takes the value derived from the PD pair.
  std::vector<std::pair<std::string, double>> l1;
};

struct RobotDescription {
  std::string name;
  std::vector<Axis> axes;  ///< the pose coordinates, in order (m = axes.size())
  PlatformKind platform = PlatformKind::kTranslating;
  double plate_ratio_m = 0.0;            ///< articulated plate: ρ, relative slide per radian of α
  PoseVector home;                       ///< the pose trajectories are offsets from (size m)
  std::vector<ChainDescription> chains;  ///< n chains
  std::vector<std::string> parameter_names;  ///< names of Φ, with units
  ParameterVector nominal_parameters;        ///< Φ of the real robot (thesis values)
  int platform_mass_parameter = -1;          ///< Φ index of the platform's translational mass
  int platform_inertia_parameter = -1;       ///< Φ index of its inertia about α (−1 if no α)
  Eigen::Vector3d gravity_mps2{0.0, 0.0, -9.81};  ///< zero for Dual-V (horizontal plane)
  /// Offsets from home (x, y, z, α; axes the robot lacks are 0) bounding the box in which we
  /// verified reachability and conditioning: it contains every spec §5 trajectory with margin.
  Xyza workspace_min = Xyza::Zero();
  Xyza workspace_max = Xyza::Zero();
  /// Bounds the workspace check holds over that box (robots/description: check_workspace).
  double max_condition_number = 20.0;
  double min_transmission = 0.2;
  double control_rate_hz = 1000.0;
  /// Length that turns a rotation into a comparable displacement for conditioning figures
  /// (κ of Jm·diag(1, …, 1/ℓ)), m.
  double characteristic_length_m = 0.1;
  std::string geometry_note;  ///< what we chose where the thesis is silent (robots/README.md)
  StartingTuning tuning;
};

/// True when two descriptions give the same kinematics (chains, platform, axes, home): the
/// simulator then reuses the controller's desired kinematics for the plant's metrics.
bool same_geometry(const RobotDescription& a, const RobotDescription& b);

}  // namespace pkm::robots
