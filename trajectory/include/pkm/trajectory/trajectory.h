#pragma once
// The interface every reference trajectory implements (spec §5).
//
// Coordinates: every sample is in the thesis's full 3T1R coordinates pkm::Xyza = (x, y, z [m],
// α [rad]) as OFFSETS from a robot home pose. The robot adds its home pose and keeps the axes it
// has (Dual-V: x, y, α; Delta: x, y, z); a trajectory knows nothing about robots.
#include <string_view>
#include <vector>

#include "pkm/types.h"

namespace pkm::trajectory {

/// One reference point: Xd, Ẋd, Ẍd at a time. All Xyza entries are (x, y, z, α) in m, m/s, m/s²
/// for the first three and rad, rad/s, rad/s² for α.
struct CartesianSample {
  /// The time that was asked for [s], echoed unclamped so a stream of samples keeps a monotone
  /// time axis even before the start or after the end of the trajectory.
  double time_s = 0.0;
  Xyza position = Xyza::Zero();      ///< Xd: offset from home [m, rad].
  Xyza velocity = Xyza::Zero();      ///< Ẋd [m/s, rad/s].
  Xyza acceleration = Xyza::Zero();  ///< Ẍd [m/s², rad/s²].
};

/// A reference trajectory on t ∈ [0, duration_s()]. Implementations are immutable after
/// construction (all argument checks happen there), so one object may be sampled from several
/// threads at once.
class Trajectory {
 public:
  virtual ~Trajectory();

  /// Total length [s]; positive and finite for every implementation in this library but Hold
  /// (+∞: the reference of an open-ended run).
  virtual double duration_s() const = 0;

  /// The reference at `time_s` [s]. Real-time safe: no allocation, no locks, no exceptions.
  /// The time is clamped to [0, duration_s()]: before 0 (or NaN) gives the first point at rest,
  /// after the end gives the last point at rest (zero velocity and acceleration).
  virtual CartesianSample sample(double time_s) const noexcept = 0;

  /// A short name for logs and the command line (e.g. "D.3"). The view stays valid for the
  /// lifetime of the object.
  virtual std::string_view name() const = 0;

  /// The points the trajectory is built from (way-points, pick/place stops and arc apexes), in
  /// order, so a feasibility check can report an infeasible one by index before any motion.
  virtual std::vector<Xyza> key_points() const = 0;

 protected:
  // Copying through the base would slice; concrete classes keep their copy operations.
  Trajectory() = default;
  Trajectory(const Trajectory&) = default;
  Trajectory& operator=(const Trajectory&) = default;
  Trajectory(Trajectory&&) = default;
  Trajectory& operator=(Trajectory&&) = default;
};

}  // namespace pkm::trajectory
