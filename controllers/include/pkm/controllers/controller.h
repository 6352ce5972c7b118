#pragma once
// The one interface every control law implements (spec §4). A law is configured once from its
// parameters and the controller's robot model (which may differ from the plant), then called
// every sample. Real-time contract: step() and hand_over() allocate nothing, take no lock and
// throw nothing; all buffers are sized at construction.
#include <array>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "pkm/controllers/hand_over.h"
#include "pkm/controllers/parameters.h"
#include "pkm/references/joint_reference.h"
#include "pkm/robots/parallel_robot.h"

namespace pkm::controllers {

/// What a law sees at one sample. The host fills both kinematics once per sample: `measured`
/// from the measured joints (FK warm-started from the last pose), `desired` from (Xd, Ẋd).
struct ControlInput {
  double time_s = 0.0;
  const JointVector* q = nullptr;      ///< measured joints
  const JointVector* q_dot = nullptr;  ///< measured joint rates
  const robots::Kinematics* measured = nullptr;
  const references::JointReference* reference = nullptr;  ///< qd, q̇d, q̈d (and Xd…)
  const robots::Kinematics* desired = nullptr;
  /// The previous sample's effort reached the motors as computed. False when the drives held
  /// an older command (a lost one), clipped it at a limit, or had the brakes on: the law then
  /// freezes its integrators and adaptation for this sample — conditional integration, the
  /// anti-windup of Åström & Rundqwist (ACC 1989, "Integrator windup and how to avoid it"):
  /// what was not applied must not be learnt from.
  bool applied_as_computed = true;
};

enum class [[nodiscard]] StepResult{
    kOk,
    kInvalidInput,  ///< a NaN/Inf or wrong-sized input: effort left at zero
};

/// A named scalar a law exposes each sample (estimates Φ̂, θ̂, σ̂, error norms …).
struct Diagnostic {
  std::string name;  ///< e.g. "phi_hat[plate_mass_kg]"; set at construction
  double value = 0.0;
};

/// Base of every law. The public entry points are fixed here (template method) so that input
/// validation, bumpless hand-over and the internal-force projection are written once:
///   step()      validates the input, calls the law's compute(), adds the decaying hand-over
///               offset, and applies Γ* = R Γ [4.48] on redundant robots when configured;
///   hand_over() makes the next effort equal the effort being applied, then lets the offset
///               decay with the hand-over time constant (a bumpless hot-swap);
///   reset()     back to the initial state.
/// Common parameters read by this base: "project_internal_forces" (0/1, default 1 on redundant
/// robots, as the thesis applies R to every controller), "handover_time_s" (default 0.05 s).
class Controller {
 public:
  virtual ~Controller() = default;
  Controller(const Controller&) = delete;  // a law owns integrator state: copying would fork it
  Controller& operator=(const Controller&) = delete;

  /// The registry name of the law ("dcal", "l1", …).
  virtual std::string_view law() const = 0;

  /// RT. The effort for this sample (dt = sample period, s). On invalid input (missing, NaN/Inf,
  /// wrong size) the effort is zero and nothing in the law's state changes.
  StepResult step(const ControlInput& in, double dt, JointVector& effort) noexcept;
  /// RT. Bumpless hand-over: the next step() returns `applied_effort` exactly, and the difference
  /// to the law's own effort decays as exp(−t/τ) afterwards.
  void hand_over(const JointVector& applied_effort) noexcept;
  /// Back to the initial state (estimates at their initial values, integrators at zero).
  void reset() noexcept;

  /// The joint-space stiffness and damping of the last step()'s effort: the PD part of the law
  /// (Γ's sensitivity to −q and −q̇ on the diagonal, ≥ 0), which the drives may run on their own
  /// measurement over a missed command (sim/drive_command.h). Zero for a law without one, and
  /// after an invalid input.
  const JointVector& drive_stiffness() const noexcept { return drive_kp_; }
  const JointVector& drive_damping() const noexcept { return drive_kd_; }

  /// The law's diagnostics; names fixed at construction, values updated by step().
  std::span<const Diagnostic> diagnostics() const { return diagnostics_; }
  const robots::ParallelRobot& model() const { return model_; }
  int num_actuators() const { return n_; }

 protected:
  Controller(const robots::ParallelRobot& model, const ParameterReader& reader);
  /// RT. The law itself, on validated input. Must write all n entries of `effort`.
  virtual void compute(const ControlInput& in, double dt, JointVector& effort) noexcept = 0;
  /// Reset the law's own state.
  virtual void reset_state() noexcept = 0;
  /// RT. For compute(): the PD part of this sample's effort (see drive_stiffness()).
  void set_drive_gains(const JointVector& kp, const JointVector& kd) noexcept {
    drive_kp_ = kp;
    drive_kd_ = kd;
  }

  /// Called at construction by laws that expose diagnostics (allocates; never in step()).
  std::size_t add_diagnostic(std::string name) {
    diagnostics_.push_back({std::move(name), 0.0});
    return diagnostics_.size() - 1;
  }
  void set_diagnostic(std::size_t index, double value) noexcept {
    diagnostics_[index].value = value;
  }

 private:
  robots::ParallelRobot model_;  // the controller's model: nominal geometry and parameters
  int n_ = 0;
  bool project_ = false;
  HandOver handover_{0, 0.05};
  std::vector<Diagnostic> diagnostics_;
  JointVector drive_kp_, drive_kd_;
};

}  // namespace pkm::controllers
