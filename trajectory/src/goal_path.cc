#include "pkm/trajectory/goal_path.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace pkm::trajectory {
namespace {

using Coeffs = std::array<Xyza, 6>;

// The quintic in τ ∈ [0, 1] from (x0, ẋ0, ẍ0) to (x1, 0, 0) over T seconds (goal_path.h).
Coeffs boundary_quintic(const Xyza& x0, const Xyza& v0, const Xyza& a0, const Xyza& x1, double T) {
  Coeffs c;
  c[0] = x0;
  c[1] = v0 * T;
  c[2] = a0 * (T * T / 2);
  const Xyza A = x1 - c[0] - c[1] - c[2], B = -c[1] - 2 * c[2], C = -2 * c[2];
  c[3] = 10 * A - 4 * B + C / 2;
  c[4] = -15 * A + 7 * B - C;
  c[5] = 6 * A - 3 * B + C / 2;
  return c;
}

// p and its first three derivatives with respect to τ.
struct InTau {
  Xyza p, d1, d2, d3;
};
InTau evaluate(const Coeffs& c, double t) {
  InTau r;
  r.p = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
  r.d1 = c[1] + t * (2 * c[2] + t * (3 * c[3] + t * (4 * c[4] + t * 5 * c[5])));
  r.d2 = 2 * c[2] + t * (6 * c[3] + t * (12 * c[4] + t * 20 * c[5]));
  r.d3 = 6 * c[3] + t * (24 * c[4] + t * 60 * c[5]);
  return r;
}

// Whether the segment keeps its bounds (sampled at 65 points of τ; a bound of 0 is none).
bool within(const Coeffs& c, double T, const MotionBounds& b) {
  for (int k = 0; k <= 64; ++k) {
    const InTau d = evaluate(c, k / 64.0);
    for (int axis = 0; axis < 4; ++axis) {
      const bool angular = axis == 3;
      const double v = std::abs(d.d1[axis]) / T, a = std::abs(d.d2[axis]) / (T * T),
                   j = std::abs(d.d3[axis]) / (T * T * T);
      const double vb = angular ? b.angular_velocity : b.velocity;
      const double ab = angular ? b.angular_acceleration : b.acceleration;
      const double jb = angular ? b.angular_jerk : b.jerk;
      if ((vb > 0 && v > vb * (1 + 1e-9)) || (ab > 0 && a > ab * (1 + 1e-9)) ||
          (jb > 0 && j > jb * (1 + 1e-9)))
        return false;
    }
  }
  return true;
}

// The rest-to-rest quintic's time for a move D within the bounds: its peaks are 1.875 D/T,
// (10/√3) D/T² and 60 D/T³ ([5.1–5.4]), so the slowest axis and bound set T.
double rest_to_rest_time(const Xyza& D, const MotionBounds& b) {
  double T = 0;
  for (int axis = 0; axis < 4; ++axis) {
    const bool angular = axis == 3;
    const double d = std::abs(D[axis]);
    const double vb = angular ? b.angular_velocity : b.velocity;
    const double ab = angular ? b.angular_acceleration : b.acceleration;
    const double jb = angular ? b.angular_jerk : b.jerk;
    if (vb > 0) T = std::max(T, 1.875 * d / vb);
    if (ab > 0) T = std::max(T, std::sqrt(10.0 / std::sqrt(3.0) * d / ab));
    if (jb > 0) T = std::max(T, std::cbrt(60.0 * d / jb));
  }
  return T;
}

// The shortest T (to 2 %) from `guess` up at which the segment from (x0, v0, a0) keeps its
// bounds; throws when none does within 60 s.
double bounded_time(const Xyza& x0, const Xyza& v0, const Xyza& a0, const Xyza& x1,
                    const MotionBounds& b, double guess, const std::string& who) {
  for (double T = std::max(guess, 1e-3); T <= 60.0; T *= 1.02)
    if (within(boundary_quintic(x0, v0, a0, x1, T), T, b)) return T;
  throw std::invalid_argument(who + ": cannot keep its bounds from the current motion within 60 s");
}

void check_point(const GoalPoint& p, const std::string& who) {
  if (!p.offset.allFinite()) throw std::invalid_argument(who + ": a coordinate is not finite");
  if (!(p.duration_s >= 0) || !std::isfinite(p.duration_s))
    throw std::invalid_argument(who + ": expected a duration ≥ 0 s");
  const auto& b = p.bounds;
  for (double v : {b.velocity, b.acceleration, b.jerk, b.angular_velocity, b.angular_acceleration,
                   b.angular_jerk})
    if (!(v >= 0) || !std::isfinite(v)) throw std::invalid_argument(who + ": expected bounds ≥ 0");
  if (p.duration_s == 0 && !b.any())
    throw std::invalid_argument(who + ": expected a duration > 0 or bounds on its motion");
}

}  // namespace

GoalPath::GoalPath(const CartesianSample& start, std::vector<GoalPoint> points, std::string name)
    : name_(std::move(name)), points_(std::move(points)) {
  if (points_.empty()) throw std::invalid_argument(name_ + ": expected at least one way-point");
  Xyza x = start.position, v = start.velocity, a = start.acceleration;
  if (!x.allFinite() || !v.allFinite() || !a.allFinite())
    throw std::invalid_argument(name_ + ": the start state is not finite");
  double t = 0;
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const auto& p = points_[i];
    const std::string who = name_ + ", way-point " + std::to_string(i);
    check_point(p, who);
    double T = p.duration_s;
    if (T == 0)
      T = bounded_time(x, v, a, p.offset, p.bounds, rest_to_rest_time(p.offset - x, p.bounds), who);
    segments_.push_back({t, T, boundary_quintic(x, v, a, p.offset, T)});
    t += T;
    ends_s_.push_back(t);
    x = p.offset, v.setZero(), a.setZero();  // each way-point is reached at rest
  }
}

CartesianSample GoalPath::sample(double time_s) const noexcept {
  CartesianSample s;
  s.time_s = time_s;
  if (!(time_s < ends_s_.back())) {  // the end (and NaN: the start is not at rest, the end is)
    s.position = points_.back().offset;
    return s;
  }
  const double t = std::max(time_s, 0.0);
  const auto i = static_cast<std::size_t>(std::upper_bound(ends_s_.begin(), ends_s_.end(), t) -
                                          ends_s_.begin());
  const Segment& g = segments_[std::min(i, segments_.size() - 1)];
  const InTau d = evaluate(g.c, (t - g.start_s) / g.duration_s);
  s.position = d.p;
  s.velocity = d.d1 / g.duration_s;
  s.acceleration = d.d2 / (g.duration_s * g.duration_s);
  return s;
}

std::vector<Xyza> GoalPath::key_points() const {
  std::vector<Xyza> out{segments_.front().c[0]};
  for (const auto& p : points_) out.push_back(p.offset);
  return out;
}

GoalPath stop_path(const CartesianSample& now, const MotionBounds& bounds) {
  if (!(bounds.acceleration > 0 || bounds.jerk > 0) ||
      (now.velocity[3] != 0 && !(bounds.angular_acceleration > 0 || bounds.angular_jerk > 0)))
    throw std::invalid_argument(
        "stop: expected a deceleration or jerk bound for every moving axis");
  // The quintic from (x0, ẋ0, ẍ0) to rest that only brakes ends ẋ0 T/2 + ẍ0 T²/12 further; its
  // peaks are 1.5 |ẋ0|/T (deceleration) and 6 |ẋ0|/T² (jerk) from a constant velocity.
  double guess = 0;
  for (int axis = 0; axis < 4; ++axis) {
    const double v = std::abs(now.velocity[axis]);
    const double ab = axis == 3 ? bounds.angular_acceleration : bounds.acceleration;
    const double jb = axis == 3 ? bounds.angular_jerk : bounds.jerk;
    if (ab > 0) guess = std::max(guess, 1.5 * v / ab);
    if (jb > 0) guess = std::max(guess, std::sqrt(6 * v / jb));
  }
  MotionBounds braking = bounds;
  braking.velocity = braking.angular_velocity = 0;  // braking never goes faster than now
  for (double T = std::max(guess, 1e-3); T <= 60.0; T *= 1.02) {
    const Xyza end = now.position + now.velocity * (T / 2) + now.acceleration * (T * T / 12);
    if (within(boundary_quintic(now.position, now.velocity, now.acceleration, end, T), T, braking))
      return GoalPath(now, {GoalPoint{end, T, {}}}, "stop");
  }
  throw std::invalid_argument("stop: cannot come to rest within its bounds in 60 s");
}

}  // namespace pkm::trajectory
