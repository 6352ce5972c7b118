#include "pkm/motions/motion_queue.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace pkm::motions {

std::string_view to_string(GoalState state) noexcept {
  switch (state) {
    case GoalState::kQueued:
      return "queued";
    case GoalState::kActive:
      return "active";
    case GoalState::kSucceeded:
      return "succeeded";
    case GoalState::kReplaced:
      return "replaced";
    case GoalState::kCanceled:
      return "canceled";
    case GoalState::kAborted:
      return "aborted";
  }
  return "?";
}

GoalProgress MotionQueue::GoalRecord::at(long long k) const {
  GoalProgress p{id, GoalState::kQueued, start_k, end_k, 0.0};
  const long long length = std::max(1LL, end_k - start_k);
  p.fraction = std::clamp(static_cast<double>(k - start_k) / static_cast<double>(length), 0.0, 1.0);
  if (cut_k >= 0 && k >= cut_k) {
    p.state = cut_as;
    p.end_k = cut_k;
    p.fraction =
        std::clamp(static_cast<double>(cut_k - start_k) / static_cast<double>(length), 0.0, 1.0);
  } else if (k >= end_k) {
    p.state = GoalState::kSucceeded;
  } else if (k >= start_k) {
    p.state = GoalState::kActive;
  }
  return p;
}

MotionQueue::MotionQueue(robots::ParallelRobot robot, ParameterVector phi, double rate_hz,
                         references::FeasibilityLimits limits, Xyza hold)
    : robot_(std::move(robot)),
      phi_(std::move(phi)),
      rate_hz_(rate_hz),
      dt_(1.0 / rate_hz),
      limits_(limits) {
  if (!(rate_hz > 0) || !std::isfinite(rate_hz))
    throw std::invalid_argument("MotionQueue: the rate must be > 0 Hz");
  hold_.position = hold;
}

const MotionQueue::Piece* MotionQueue::piece_at(long long k) const noexcept {
  // The last piece starting at or before k.
  const auto it = std::upper_bound(pieces_.begin(), pieces_.end(), k,
                                   [](long long c, const Piece& p) { return c < p.start_k; });
  return it == pieces_.begin() ? nullptr : &*(it - 1);
}

trajectory::CartesianSample MotionQueue::sample(long long k) const noexcept {
  const Piece* p = piece_at(k);
  trajectory::CartesianSample s =
      p ? p->path->sample(static_cast<double>(k - p->start_k) * dt_) : hold_;
  s.time_s = static_cast<double>(k) * dt_;
  return s;
}

long long MotionQueue::rest_from_k() const noexcept {
  return pieces_.empty() ? 0 : pieces_.back().end_k;
}

// Every cycle of the path inside the description's workspace box (offsets from home), less the
// margins: the first sample outside, said as a person reads it; "" when none is.
std::string MotionQueue::outside_workspace(const trajectory::GoalPath& path) const {
  static const char* axes[] = {"x", "y", "z", "alpha"};
  const auto& d = robot_.description();
  const long long cycles = static_cast<long long>(std::ceil(path.duration_s() * rate_hz_)) + 1;
  for (long long k = 0; k <= cycles; ++k) {
    const double t = std::min(static_cast<double>(k) * dt_, path.duration_s());
    const Xyza x = path.sample(t).position;
    for (int a = 0; a < 4; ++a) {
      if (robot_.axis_index(static_cast<robots::Axis>(a)) < 0) continue;
      const double margin = a == 3 ? kWorkspaceMarginRad : kWorkspaceMarginM;
      const double lo = d.workspace_min[a] + margin, hi = d.workspace_max[a] - margin;
      if (x[a] >= lo && x[a] <= hi) continue;
      char what[200];
      std::snprintf(what, sizeof what,
                    "at %.3f s: %s offset %.4f %s outside the workspace (%.4f to %.4f: the "
                    "robot's box less a %g %s margin for the tracking)",
                    t, axes[a], x[a], a == 3 ? "rad" : "m", lo, hi, margin, a == 3 ? "rad" : "m");
      return what;
    }
  }
  return {};
}

Decision MotionQueue::take(std::shared_ptr<const trajectory::GoalPath> path, long long start_k,
                           bool check) {
  Decision d;
  d.start_k = start_k;
  d.end_k = start_k + static_cast<long long>(std::ceil(path->duration_s() * rate_hz_ - 1e-9));
  if (check) {
    d.reason = outside_workspace(*path);
    if (!d.reason.empty()) return d;
  }
  d.feasibility = references::check_feasibility(robot_, *path, phi_, rate_hz_, limits_);
  if (check && !d.feasibility.feasible) {
    d.reason = d.feasibility.failure;
    return d;
  }
  d.accepted = true;
  return d;
}

// Whatever was planned from cycle k on gives way: later pieces go, the goals not done by k end
// there as `why` (a queued one that never started too).
void MotionQueue::cut_at(long long k, GoalState why) {
  while (!pieces_.empty() && pieces_.back().start_k >= k) pieces_.pop_back();
  if (!pieces_.empty()) pieces_.back().end_k = std::min(pieces_.back().end_k, k);
  for (auto& g : goals_)
    if (g.cut_k < 0 && g.end_k > k) {
      g.cut_k = k;
      g.cut_as = why;
    }
}

Decision MotionQueue::submit(const Goal& goal, long long earliest_k) {
  Decision refused;
  if (goal.points.empty()) {
    refused.reason = "a goal needs at least one way-point";
    return refused;
  }
  for (const auto& g : goals_)
    if (g.id == goal.id && (g.cut_k < 0 || g.cut_k > earliest_k) && g.end_k > earliest_k) {
      refused.reason = "goal " + std::to_string(goal.id) + " is already queued or running";
      return refused;
    }
  const long long start_k =
      goal.replace ? std::max(goal.replace_at_k, earliest_k) : std::max(rest_from_k(), earliest_k);
  std::shared_ptr<const trajectory::GoalPath> path;
  try {
    path = std::make_shared<const trajectory::GoalPath>(sample(start_k), goal.points,
                                                        "goal " + std::to_string(goal.id));
  } catch (const std::invalid_argument& e) {
    refused.reason = e.what();
    return refused;
  }
  Decision d = take(path, start_k, /*check=*/true);
  if (!d.accepted) return d;  // nothing changed
  if (goal.replace) cut_at(start_k, GoalState::kReplaced);
  pieces_.push_back({start_k, d.end_k, std::move(path)});
  goals_.push_back({goal.id, start_k, d.end_k});
  return d;
}

Decision MotionQueue::cancel(long long earliest_k, const trajectory::MotionBounds& bounds) {
  if (rest_from_k() <= earliest_k) {  // at rest by then: nothing to stop, only the queue
    cut_at(earliest_k, GoalState::kCanceled);
    Decision d;
    d.accepted = true;
    d.start_k = d.end_k = earliest_k;
    return d;
  }
  std::shared_ptr<const trajectory::GoalPath> path;
  try {
    path = std::make_shared<const trajectory::GoalPath>(
        trajectory::stop_path(sample(earliest_k), bounds));
  } catch (const std::invalid_argument& e) {
    Decision refused;
    refused.reason = std::string("cancel: ") + e.what();
    return refused;
  }
  Decision d = take(path, earliest_k, /*check=*/false);
  if (!d.feasibility.feasible) d.reason = "the stop path is not feasible: " + d.feasibility.failure;
  cut_at(earliest_k, GoalState::kCanceled);
  pieces_.push_back({earliest_k, d.end_k, std::move(path)});
  return d;
}

void MotionQueue::abort(long long k) {
  for (auto& g : goals_)
    if (g.cut_k < 0 && g.end_k > k) {
      g.cut_k = k;
      g.cut_as = GoalState::kAborted;
    }
}

void MotionQueue::restart(long long k, const Xyza& at_rest) {
  cut_at(k, GoalState::kAborted);
  trajectory::CartesianSample rest;
  rest.position = at_rest;
  auto hold = std::make_shared<const trajectory::GoalPath>(
      rest, std::vector<trajectory::GoalPoint>{{at_rest, dt_, {}}}, "hold after a reset");
  pieces_.push_back({k, k, std::move(hold)});
}

std::vector<GoalProgress> MotionQueue::progress(long long k) const {
  std::vector<GoalProgress> out;
  out.reserve(goals_.size());
  for (const auto& g : goals_) out.push_back(g.at(k));
  return out;
}

void MotionQueue::forget_before(long long k) {
  // A piece is needed while it or a later one covers some cycle ≥ k: keep the one at k.
  std::size_t first = 0;
  while (first + 1 < pieces_.size() && pieces_[first + 1].start_k <= k) ++first;
  pieces_.erase(pieces_.begin(), pieces_.begin() + static_cast<long>(first));
  goals_.erase(std::remove_if(goals_.begin(), goals_.end(),
                              [&](const GoalRecord& g) {
                                const auto s = g.at(k).state;
                                return s != GoalState::kQueued && s != GoalState::kActive;
                              }),
               goals_.end());
}

}  // namespace pkm::motions
