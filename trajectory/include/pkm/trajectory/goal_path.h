#pragma once
// A motion an application asks for (a goal): way-points in task space, each reached at rest,
// from the reference being streamed now — its pose, velocity and acceleration — so that taking
// the goal makes no step in the reference, whatever the robot was doing. Each segment is timed
// by its own duration or by bounds on velocity, acceleration and jerk (the slowest axis sets
// it). A cancel is the same shape: a path to rest from the current reference (stop_path).
//
// The first segment is the quintic that meets the current state: per axis
//   p(τ) = c0 + c1 τ + … + c5 τ⁵, τ = (t − t0)/T, with p(0) = x0, p'(0) = ẋ0 T, p''(0) = ẍ0 T²,
//   p(1) = x1, p'(1) = p''(1) = 0;
// from rest it is the thesis's quintic law [5.1–5.4] (10τ³ − 15τ⁴ + 6τ⁵), which the others are.
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "pkm/trajectory/trajectory.h"
#include "pkm/types.h"

namespace pkm::trajectory {

/// Bounds on a segment's motion; 0: not bounded. Linear ones bound x, y, z (m/s, m/s², m/s³) —
/// each axis alone —, angular ones α (rad/s, rad/s², rad/s³).
struct MotionBounds {
  double velocity = 0, acceleration = 0, jerk = 0;
  double angular_velocity = 0, angular_acceleration = 0, angular_jerk = 0;
  bool any() const {
    return velocity > 0 || acceleration > 0 || jerk > 0 || angular_velocity > 0 ||
           angular_acceleration > 0 || angular_jerk > 0;
  }
};

/// One way-point of a goal: where (offset from home) and how the segment to it is timed — its
/// duration, or (duration 0) the bounds.
struct GoalPoint {
  Xyza offset = Xyza::Zero();
  double duration_s = 0;
  MotionBounds bounds;
};

class GoalPath final : public Trajectory {
 public:
  /// From `start` (its position, velocity, acceleration; its time is ignored: the path's own
  /// time starts at 0) through `points`. Throws std::invalid_argument naming the point and why:
  /// no point, a coordinate not finite, neither a duration > 0 nor a bound, a bound < 0, a
  /// segment that cannot meet its bounds from the start's motion within 60 s.
  GoalPath(const CartesianSample& start, std::vector<GoalPoint> points, std::string name = "goal");

  double duration_s() const override { return ends_s_.back(); }
  /// Real-time safe (binary search over the segments).
  CartesianSample sample(double time_s) const noexcept override;
  std::string_view name() const override { return name_; }
  std::vector<Xyza> key_points() const override;
  /// The time way-point `index` is reached.
  double arrival_time_s(std::size_t index) const { return ends_s_[index]; }
  std::size_t size() const { return points_.size(); }

 private:
  struct Segment {
    double start_s = 0, duration_s = 0;
    std::array<Xyza, 6> c;  // per-axis coefficients in τ
  };
  std::string name_;
  std::vector<GoalPoint> points_;
  std::vector<Segment> segments_;
  std::vector<double> ends_s_;
};

/// A cancel: from `now` to rest within `bounds` (deceleration and jerk: velocity bounds are not
/// needed to stop), no step in the reference; the rest pose is where the quintic that meets
/// `now`'s velocity ends — ẋ0 T / 2 further along each axis, T from the bounds.
GoalPath stop_path(const CartesianSample& now, const MotionBounds& bounds);

}  // namespace pkm::trajectory
