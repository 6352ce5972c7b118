#pragma once
// Joint-space references from Cartesian trajectories, and the feasibility check that runs before
// any motion: every key point (by index) and every sample at the control rate must be reachable,
// well conditioned and need efforts within the actuator limits.
#include <string>
#include <string_view>
#include <vector>

#include "pkm/robots/parallel_robot.h"
#include "pkm/trajectory/trajectory.h"

namespace pkm::references {

/// One reference sample: the platform's (Xd, Ẋd, Ẍd) and the joints' (qd, q̇d, q̈d).
struct JointReference {
  double time_s = 0.0;
  PoseVector X, X_dot, X_ddot;
  JointVector q, q_dot, q_ddot;
};

/// RT. Reference at one Cartesian sample: qd = IK(Xd), q̇d = Jm Ẋd, q̈d = Jm Ẍd + J̇m Ẋd [5.5–5.6].
/// `k` receives the kinematics at (Xd, Ẋd) (controllers reuse it for Yd).
robots::GeometryStatus joint_reference(const robots::ParallelRobot& robot,
                                       const trajectory::CartesianSample& sample,
                                       JointReference& out, robots::Kinematics& k) noexcept;

struct FeasibilityLimits {
  double max_condition_number = 20.0;  ///< κ(Jm·diag(1,…,1/ℓ)) bound ("away from singularity")
  double min_transmission = 0.2;       ///< |u·a'|/(|u||a'|) per chain
  double max_effort_ratio = 1.0;       ///< peak |Γ_i| / limit_i
};

struct FeasibilityReport {
  bool feasible = false;
  std::string failure;  ///< empty when feasible; else "key point 3 (…): unreachable" or a time
  int samples = 0;
  double worst_condition_number = 0.0;
  double min_transmission = 1.0;
  double min_closure_margin = 1.0;
  JointVector peak_effort;         ///< max over samples of |Γ_i| (N·m or N)
  double peak_effort_ratio = 0.0;  ///< max_i peak_effort_i / limit_i
};

/// Checks `trajectory` on `robot` with dynamic parameters `phi` (add the payload with
/// parameters_with_payload), sampling at `rate_hz`. Efforts are the model's minimal-norm
/// inverse dynamics Γ = M q̈d + C q̇d + G. Not RT (allocates, computes SVDs).
FeasibilityReport check_feasibility(const robots::ParallelRobot& robot,
                                    const trajectory::Trajectory& trajectory,
                                    const ParameterVector& phi, double rate_hz,
                                    const FeasibilityLimits& limits = {});

/// Φ with a payload rigidly added to the platform (mass kg, inertia about the vertical kg·m²).
ParameterVector parameters_with_payload(const robots::ParallelRobot& robot, ParameterVector phi,
                                        double mass_kg, double inertia_kgm2);

/// A spec §5 trajectory on the robot the thesis ran it on, with the payload of its experiment.
struct ThesisTrajectory {
  const char* robot;
  const char* trajectory;  ///< a trajectory::builtin_names() entry
  double payload_kg;
  double payload_inertia_kgm2;
};
/// Delta pick-and-place (nominal and +120 g, experiments 5–6), Dual-V D.1/D.2 with payload
/// (experiments 2, 4: the thesis does not quantify it; we use 0.5 kg, a 5 cm-radius disc),
/// VELOCE D.3 and ARROW D.4 nominal (experiments 7–9).
std::vector<ThesisTrajectory> thesis_trajectories();
/// The trajectory the thesis ran on `robot` (the first of thesis_trajectories() for it); nullptr
/// for a robot the thesis did not run (one's own: name a trajectory).
const char* thesis_trajectory_for(std::string_view robot);

}  // namespace pkm::references
