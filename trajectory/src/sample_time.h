#pragma once
// Internal: the time clamping every Trajectory::sample() applies.

namespace pkm::trajectory::internal {

/// `time_s` clamped to [0, duration_s]; NaN maps to 0 (the first point at rest), so a corrupt
/// clock can never make a sample NaN.
constexpr double clamp_to_duration(double time_s, double duration_s) noexcept {
  if (!(time_s > 0.0)) return 0.0;
  return time_s < duration_s ? time_s : duration_s;
}

}  // namespace pkm::trajectory::internal
