#pragma once
// Φ̂ for the adaptive laws: the entries chosen by the "adapt" mask are estimated, the others stay
// at the model's nominal values (Yn Φn + Yu Φ̂u [2.5]). Element-wise projected gradient
// [3.31]: φ̂˙_i = k_i ψ_i, except 0 when φ̂_i is at a bound and ψ_i points outward.
#include <string>

#include "pkm/controllers/parameters.h"
#include "pkm/robots/parallel_robot.h"

namespace pkm::controllers {

class ParameterEstimate {
 public:
  /// Reads (all optional): "adapt" (mask over Φ, default: the platform mass and inertia — the
  /// payload-dependent entries), "adaptation_gain" (k, one per adapted entry or one for all,
  /// default 1), "initial_estimate" (per adapted entry, default 0: "from 0" as in the thesis),
  /// "estimate_bound" (|φ̂_i| ≤ φb_i, default 10 × |nominal| + 1).
  ParameterEstimate(const robots::ParallelRobot& model, const ParameterReader& reader);

  void reset() noexcept { phi_ = initial_; }
  /// RT. One explicit step of the projected gradient law with rate k ∘ ψ.
  void update(const ParameterVector& psi, double dt) noexcept;
  /// RT. Sets the estimate directly (clamped to the bounds).
  void set(const ParameterVector& phi) noexcept;

  const ParameterVector& value() const { return phi_; }
  bool adapted(int i) const { return mask_[i]; }
  double bound(int i) const { return bound_[i]; }
  int size() const { return static_cast<int>(phi_.size()); }
  /// "phi_hat[<parameter name>]" for each adapted entry (diagnostic names).
  std::vector<std::string> diagnostic_names(const robots::ParallelRobot& model) const;

 private:
  ParameterVector phi_, initial_, gain_, bound_;
  Eigen::Matrix<bool, Eigen::Dynamic, 1, 0, kMaxParameters, 1> mask_;
};

/// RT. Γ* = R Γ [4.48] with R at the given kinematics (identity for non-redundant robots).
void project_internal_forces(const robots::ParallelRobot& model, const robots::Kinematics& k,
                             JointVector& effort) noexcept;

}  // namespace pkm::controllers
