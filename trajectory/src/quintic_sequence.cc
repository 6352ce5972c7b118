#include "pkm/trajectory/quintic_sequence.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "pkm/trajectory/quintic_timing.h"
#include "sample_time.h"

namespace pkm::trajectory {
namespace {

constexpr const char* kAxisNames[] = {"x", "y", "z", "alpha"};

[[noreturn]] void throw_invalid(const std::string& sequence_name, std::size_t index,
                                const std::string& reason) {
  std::ostringstream message;
  message << "QuinticSequence \"" << sequence_name << "\": waypoint " << index << ": " << reason;
  throw std::invalid_argument(message.str());
}

}  // namespace

QuinticSequence::QuinticSequence(std::vector<Waypoint> waypoints, std::string name)
    : name_(std::move(name)), waypoints_(std::move(waypoints)) {
  if (waypoints_.size() < 2) {
    std::ostringstream message;
    message << "QuinticSequence \"" << name_ << "\": needs at least 2 waypoints, got "
            << waypoints_.size();
    throw std::invalid_argument(message.str());
  }
  arrival_times_s_.reserve(waypoints_.size());
  for (std::size_t k = 0; k < waypoints_.size(); ++k) {
    const Waypoint& waypoint = waypoints_[k];
    for (int axis = 0; axis < 4; ++axis) {
      if (!std::isfinite(waypoint.offset[axis])) {
        std::ostringstream reason;
        reason << "offset " << kAxisNames[axis] << " is not finite (" << waypoint.offset[axis]
               << ")";
        throw_invalid(name_, k, reason.str());
      }
    }
    if (k == 0) {
      arrival_times_s_.push_back(0.0);  // the first segment_time_s is ignored
      continue;
    }
    if (!(waypoint.segment_time_s > 0.0) || !std::isfinite(waypoint.segment_time_s)) {
      std::ostringstream reason;
      reason << "segment_time_s must be > 0 and finite, got " << waypoint.segment_time_s;
      throw_invalid(name_, k, reason.str());
    }
    const double arrival_s = arrival_times_s_.back() + waypoint.segment_time_s;
    if (!std::isfinite(arrival_s)) {
      throw_invalid(name_, k, "total duration up to this waypoint overflows");
    }
    arrival_times_s_.push_back(arrival_s);
  }
}

CartesianSample QuinticSequence::sample(double time_s) const noexcept {
  CartesianSample out;  // velocity and acceleration start at zero: the rest state
  out.time_s = time_s;
  const double t = internal::clamp_to_duration(time_s, duration_s());
  if (t >= duration_s()) {
    out.position = waypoints_.back().offset;
    return out;
  }
  // Segment k runs from waypoint k to k+1: k is the last waypoint reached by t. t ∈ [0, t_n−1)
  // so the search lands on k ∈ [0, n−2].
  const auto next = std::upper_bound(arrival_times_s_.begin(), arrival_times_s_.end(), t);
  const auto k = static_cast<std::size_t>(std::distance(arrival_times_s_.begin(), next) - 1);
  const Xyza& from = waypoints_[k].offset;
  const Xyza& to = waypoints_[k + 1].offset;
  const double segment_time_s = waypoints_[k + 1].segment_time_s;

  // [5.1–5.4]: Xd = X_k + D s(τ), Ẋd = D s'/T, Ẍd = D s''/T².
  const QuinticTiming timing = quintic_timing((t - arrival_times_s_[k]) / segment_time_s);
  const Xyza displacement = to - from;
  out.position = from + timing.s * displacement;
  out.velocity = (timing.ds_dtau / segment_time_s) * displacement;
  out.acceleration = (timing.d2s_dtau2 / (segment_time_s * segment_time_s)) * displacement;
  return out;
}

}  // namespace pkm::trajectory

namespace pkm::trajectory {
std::vector<Xyza> QuinticSequence::key_points() const {
  std::vector<Xyza> points;
  points.reserve(waypoints_.size());
  for (const auto& w : waypoints_) points.push_back(w.offset);
  return points;
}
}  // namespace pkm::trajectory
