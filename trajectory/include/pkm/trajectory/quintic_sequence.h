#pragma once
// Point-to-point quintic motions through a list of way-points (spec §5.1, [5.1–5.6]).
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "pkm/trajectory/trajectory.h"
#include "pkm/types.h"

namespace pkm::trajectory {

/// One way-point of a QuinticSequence.
struct Waypoint {
  /// (x, y, z [m], α [rad]) offset from the robot's home pose.
  Xyza offset = Xyza::Zero();
  /// Time to move from the previous way-point to this one [s]. Ignored (not even checked) for
  /// the first way-point, which is where the sequence starts.
  double segment_time_s = 0.0;
};

/// Straight-line motions X_{k} → X_{k+1}, each timed by the quintic law:
///   Xd(t) = X_k + D s(τ),  D = X_{k+1} − X_k,  τ = (t − t_k)/T_{k+1}   [5.1–5.4]
///   Ẋd = D s'(τ)/T,  Ẍd = D s''(τ)/T²
/// Velocity and acceleration are zero at every way-point, so the robot stops at each one.
///
/// Smoothness caveat (spec §5.1): position, velocity and acceleration are continuous, but the
/// JERK IS DISCONTINUOUS at every way-point, including the first and last: the jerk at both ends
/// of a segment is 60·D/T³ (same sign at both ends; see QuinticTiming), so at X_k it jumps from
/// 60·D_k/T_k³ to 60·D_{k+1}/T_{k+1}³ (and from/to 0 at the start and end). RISE's analysis
/// assumes references smooth up to the 3rd/4th derivative; this reference does not satisfy it.
/// This is the thesis's own reference, kept as it is.
class QuinticSequence final : public Trajectory {
 public:
  /// Way-point k is reached at time t_k = Σ_{j=1..k} waypoints[j].segment_time_s; t_0 = 0.
  /// Throws std::invalid_argument, naming the sequence, the way-point index and the reason, if:
  /// fewer than 2 way-points; any coordinate of any way-point is not finite; any segment_time_s
  /// (way-points 1..n−1) is not > 0 and finite; or the total duration overflows.
  /// Not real-time safe (allocates).
  explicit QuinticSequence(std::vector<Waypoint> waypoints, std::string name = "quintic");

  double duration_s() const override { return arrival_times_s_.back(); }

  /// O(log n) binary search over the precomputed arrival times; no allocation. At exactly t_k
  /// the result is X_k at rest, bit for bit.
  CartesianSample sample(double time_s) const noexcept override;

  std::string_view name() const override { return name_; }

  /// The way-points as given (for feasibility checks by index).
  const std::vector<Waypoint>& waypoints() const { return waypoints_; }
  std::vector<Xyza> key_points() const override;

  /// Time at which way-point `index` is reached [s]. Precondition: index < waypoints().size()
  /// (checked only by the vector's own debug assertions).
  double arrival_time_s(std::size_t index) const { return arrival_times_s_[index]; }

 private:
  std::string name_;
  std::vector<Waypoint> waypoints_;
  std::vector<double> arrival_times_s_;  // arrival_times_s_[k] = t_k; non-decreasing
};

}  // namespace pkm::trajectory
