#include "pkm/controllers/parameter_estimate.h"

#include <algorithm>
#include <cmath>

namespace pkm::controllers {

ParameterEstimate::ParameterEstimate(const robots::ParallelRobot& model,
                                     const ParameterReader& reader) {
  const int p = model.num_parameters();
  const auto& d = model.description();
  const ParameterVector nominal = model.nominal_parameters();
  Eigen::VectorXd default_mask = Eigen::VectorXd::Zero(p);
  default_mask[d.platform_mass_parameter] = 1.0;
  if (d.platform_inertia_parameter >= 0) default_mask[d.platform_inertia_parameter] = 1.0;
  const Eigen::VectorXd mask = reader.vector("adapt", p, default_mask);
  mask_.resize(p);
  int adapted = 0;
  for (int i = 0; i < p; ++i) {
    if (mask[i] != 0.0 && mask[i] != 1.0)
      throw ParameterError("law " + reader.law() + ": 'adapt' entries must be 0 or 1");
    mask_[i] = mask[i] == 1.0;
    adapted += mask_[i];
  }
  if (adapted == 0) throw ParameterError("law " + reader.law() + ": 'adapt' selects no parameter");
  const Eigen::VectorXd gain =
      reader.vector("adaptation_gain", adapted, Eigen::VectorXd::Ones(adapted));
  const Eigen::VectorXd init =
      reader.vector("initial_estimate", adapted, Eigen::VectorXd::Zero(adapted));
  Eigen::VectorXd default_bound(adapted);
  for (int i = 0, j = 0; i < p; ++i)
    if (mask_[i]) default_bound[j++] = 10.0 * std::abs(nominal[i]) + 1.0;
  const Eigen::VectorXd bound = reader.vector("estimate_bound", adapted, default_bound);
  gain_ = ParameterVector::Zero(p);
  bound_ = ParameterVector::Constant(p, INFINITY);
  initial_ = nominal;
  for (int i = 0, j = 0; i < p; ++i) {
    if (!mask_[i]) continue;
    if (!(gain[j] >= 0))
      throw ParameterError("law " + reader.law() + ": 'adaptation_gain' must be ≥ 0");
    if (!(bound[j] > 0))
      throw ParameterError("law " + reader.law() + ": 'estimate_bound' must be > 0");
    if (std::abs(init[j]) > bound[j])
      throw ParameterError("law " + reader.law() + ": 'initial_estimate' outside 'estimate_bound'");
    gain_[i] = gain[j];
    bound_[i] = bound[j];
    initial_[i] = init[j];
    ++j;
  }
  phi_ = initial_;
}

void ParameterEstimate::update(const ParameterVector& psi, double dt) noexcept {
  for (int i = 0; i < phi_.size(); ++i) {
    if (!mask_[i]) continue;
    const double rate = gain_[i] * psi[i];
    // [3.31]: no motion outward from a bound; clamp what a finite step overshoots.
    if ((phi_[i] >= bound_[i] && rate > 0) || (phi_[i] <= -bound_[i] && rate < 0)) continue;
    phi_[i] = std::clamp(phi_[i] + dt * rate, -bound_[i], bound_[i]);
  }
}

void ParameterEstimate::set(const ParameterVector& phi) noexcept {
  for (int i = 0; i < phi_.size(); ++i)
    if (mask_[i]) phi_[i] = std::clamp(phi[i], -bound_[i], bound_[i]);
}

std::vector<std::string> ParameterEstimate::diagnostic_names(
    const robots::ParallelRobot& model) const {
  std::vector<std::string> names;
  for (int i = 0; i < phi_.size(); ++i)
    if (mask_[i]) names.push_back("phi_hat[" + model.description().parameter_names[i] + "]");
  return names;
}

void project_internal_forces(const robots::ParallelRobot& model, const robots::Kinematics& k,
                             JointVector& effort) noexcept {
  if (!model.is_redundant()) return;
  JointMatrix R;
  model.internal_force_projector(k, R);
  effort = R * effort;  // [4.48] Γ* = R Γ
}

}  // namespace pkm::controllers
