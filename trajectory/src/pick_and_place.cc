#include "pkm/trajectory/pick_and_place.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "pkm/trajectory/quintic_timing.h"
#include "sample_time.h"

namespace pkm::trajectory {
namespace {

constexpr const char* kStopNames[PickAndPlace::kStopCount] = {"pick 1", "place 1", "pick 2",
                                                              "place 2"};

[[noreturn]] void throw_invalid(const std::string& reason) {
  throw std::invalid_argument("PickAndPlace: " + reason);
}

std::string describe_stop(std::size_t index) {
  std::ostringstream text;
  text << "stops_xy_m[" << index << "] (" << kStopNames[index] << ")";
  return text.str();
}

void validate(const PickAndPlaceParams& params) {
  for (std::size_t k = 0; k < PickAndPlace::kStopCount; ++k) {
    if (!params.stops_xy_m[k].allFinite()) {
      std::ostringstream reason;
      reason << describe_stop(k) << " is not finite: (" << params.stops_xy_m[k].x() << ", "
             << params.stops_xy_m[k].y() << ")";
      throw_invalid(reason.str());
    }
  }
  for (std::size_t k = 0; k < PickAndPlace::kStopCount; ++k) {
    const std::size_t next = (k + 1) % PickAndPlace::kStopCount;
    if (params.stops_xy_m[k] == params.stops_xy_m[next]) {
      throw_invalid(describe_stop(k) + " and " + describe_stop(next) +
                    " coincide; each move needs a nonzero chord");
    }
  }
  if (!(params.apex_height_m >= 0.0) || !std::isfinite(params.apex_height_m)) {
    std::ostringstream reason;
    reason << "apex_height_m must be >= 0 and finite, got " << params.apex_height_m;
    throw_invalid(reason.str());
  }
  if (!(params.move_time_s > 0.0) || !std::isfinite(params.move_time_s)) {
    std::ostringstream reason;
    reason << "move_time_s must be > 0 and finite, got " << params.move_time_s;
    throw_invalid(reason.str());
  }
  if (!(params.dwell_time_s >= 0.0) || !std::isfinite(params.dwell_time_s)) {
    std::ostringstream reason;
    reason << "dwell_time_s must be >= 0 and finite, got " << params.dwell_time_s;
    throw_invalid(reason.str());
  }
  if (!std::isfinite(PickAndPlace::kStopCount * (params.dwell_time_s + params.move_time_s))) {
    throw_invalid("the cycle duration 4 (dwell_time_s + move_time_s) overflows");
  }
}

Xyza at_pick_place_level(const Eigen::Vector2d& xy_m, double z_m = 0.0) {
  return Xyza(xy_m.x(), xy_m.y(), z_m, 0.0);
}

}  // namespace

PickAndPlace::PickAndPlace(const PickAndPlaceParams& params, std::string name)
    : params_(params), name_(std::move(name)) {
  validate(params_);
  stop_period_s_ = params_.dwell_time_s + params_.move_time_s;
  for (std::size_t k = 0; k < kStopCount; ++k) {
    const Eigen::Vector2d& from = params_.stops_xy_m[k];
    const Eigen::Vector2d& to = params_.stops_xy_m[(k + 1) % kStopCount];
    const Eigen::Vector2d chord = to - from;
    moves_[k].midpoint_xy_m = 0.5 * (from + to);
    moves_[k].unit_chord = chord.normalized();  // nonzero: checked in validate()
    moves_[k].half_chord_m = 0.5 * chord.norm();
  }
}

CartesianSample PickAndPlace::sample(double time_s) const noexcept {
  CartesianSample out;  // velocity and acceleration start at zero: the rest state
  out.time_s = time_s;
  const double t = internal::clamp_to_duration(time_s, duration_s());
  if (t >= duration_s()) {
    out.position = at_pick_place_level(params_.stops_xy_m[0]);
    return out;
  }
  const auto stop = std::min(static_cast<std::size_t>(t / stop_period_s_), kStopCount - 1);
  const double time_at_stop_s = t - static_cast<double>(stop) * stop_period_s_;
  if (time_at_stop_s < params_.dwell_time_s) {
    out.position = at_pick_place_level(params_.stops_xy_m[stop]);
    return out;
  }

  // θ = π s(τ): the quintic law [5.1] drives the angle along the semi-ellipse, so the move
  // starts and ends with θ̇ = θ̈ = 0.
  const double move_time_s = params_.move_time_s;
  const QuinticTiming timing =
      quintic_timing((time_at_stop_s - params_.dwell_time_s) / move_time_s);
  constexpr double kPi = std::numbers::pi;
  const double theta = kPi * timing.s;
  const double theta_dot = kPi * timing.ds_dtau / move_time_s;
  const double theta_ddot = kPi * timing.d2s_dtau2 / (move_time_s * move_time_s);
  const double cos_theta = std::cos(theta);
  const double sin_theta = std::sin(theta);

  // Along the chord: c(θ) = −(D/2) cos θ, measured from the midpoint along û.
  const Move& move = moves_[stop];
  const double half = move.half_chord_m;
  const double chord_position = -half * cos_theta;
  const double chord_velocity = half * sin_theta * theta_dot;
  const double chord_acceleration =
      half * (cos_theta * theta_dot * theta_dot + sin_theta * theta_ddot);
  // Vertically: z(θ) = h sin θ.
  const double h = params_.apex_height_m;
  const double z = h * sin_theta;
  const double z_velocity = h * cos_theta * theta_dot;
  const double z_acceleration = h * (cos_theta * theta_ddot - sin_theta * theta_dot * theta_dot);

  out.position.head<2>() = move.midpoint_xy_m + chord_position * move.unit_chord;
  out.position[2] = z;
  out.velocity.head<2>() = chord_velocity * move.unit_chord;
  out.velocity[2] = z_velocity;
  out.acceleration.head<2>() = chord_acceleration * move.unit_chord;
  out.acceleration[2] = z_acceleration;
  return out;  // α stays 0: the Delta has no rotation
}

std::vector<Xyza> PickAndPlace::stop_points() const {
  std::vector<Xyza> points;
  points.reserve(kStopCount);
  for (const Eigen::Vector2d& stop : params_.stops_xy_m)
    points.push_back(at_pick_place_level(stop));
  return points;
}

std::vector<Xyza> PickAndPlace::apex_points() const {
  std::vector<Xyza> points;
  points.reserve(kStopCount);
  for (const Move& move : moves_) {
    points.push_back(at_pick_place_level(move.midpoint_xy_m, params_.apex_height_m));
  }
  return points;
}

}  // namespace pkm::trajectory

namespace pkm::trajectory {
std::vector<Xyza> PickAndPlace::key_points() const {
  // stop 0, apex 0, stop 1, apex 1, … : the order the platform visits them.
  const std::vector<Xyza> stops = stop_points(), apexes = apex_points();
  std::vector<Xyza> points;
  for (std::size_t k = 0; k < stops.size(); ++k) {
    points.push_back(stops[k]);
    points.push_back(apexes[k]);
  }
  return points;
}
}  // namespace pkm::trajectory
