#pragma once
// Back-to-back repetitions of one trajectory (the thesis's runs last about 20–25 s, spec §5.1).
#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

#include "pkm/trajectory/trajectory.h"

namespace pkm::trajectory {

/// Plays `base` repeatedly: sample(t) = base.sample(t − k·T_base) for the k-th repetition.
/// Seamless only because the base starts and ends at the same point at rest (every sequence in
/// this library does); the constructor checks that.
class Repeated final : public Trajectory {
 public:
  /// Closure tolerance of the constructor's check [m, rad, and per-second forms], per component.
  static constexpr double kClosureTolerance = 1e-12;

  /// Repeats `base` a whole number of times, as few as cover `min_total_duration_s`:
  /// repetitions() = max(1, ceil(min_total_duration_s / T_base)), where a ratio within 1e-9 of
  /// a whole number counts as that number (so 3 × 0.4 s asks for 3 repetitions, not 4, despite
  /// rounding). duration_s() = repetitions() · T_base.
  /// Throws std::invalid_argument if: base is null; T_base is not > 0 and finite;
  /// min_total_duration_s is negative or not finite; more than 1e9 repetitions would be needed;
  /// or base does not start and end at the same position at rest (|Δposition|, |velocity| and
  /// |acceleration| at t = 0 and t = T_base each ≤ kClosureTolerance, per component).
  /// Not real-time safe.
  Repeated(std::unique_ptr<Trajectory> base, double min_total_duration_s);

  double duration_s() const override { return duration_s_; }

  /// O(1) plus the base's sample(); no allocation. time_s in the result is the global time.
  CartesianSample sample(double time_s) const noexcept override;

  /// "<base name> x<repetitions>", e.g. "D.1 x10".
  std::string_view name() const override { return name_; }

  std::size_t repetitions() const { return repetitions_; }
  const Trajectory& base() const { return *base_; }
  std::vector<Xyza> key_points() const override { return base_->key_points(); }

 private:
  std::unique_ptr<Trajectory> base_;
  double base_duration_s_;
  std::size_t repetitions_;
  double duration_s_;
  std::string name_;
};

}  // namespace pkm::trajectory
