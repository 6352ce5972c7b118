#include "pkm/trajectory/retimed_reference.h"

#include <stdexcept>
#include <string>

namespace pkm::trajectory {
namespace {

// The quintic from p0 at rest (v0 = a0 = 0) at t = 0 to (p1, v1, a1) at t = T, per axis:
// p(t) = p0 + c3 t³ + c4 t⁴ + c5 t⁵ with the six boundary conditions met exactly.
CartesianSample reentry(const Xyza& p0, const CartesianSample& to, double t, double T) noexcept {
  const Xyza h = to.position - p0;
  const Xyza& v1 = to.velocity;
  const Xyza& a1 = to.acceleration;
  const Xyza c3 = (20.0 * h - 8.0 * T * v1 + T * T * a1) / (2.0 * T * T * T);
  const Xyza c4 = (-30.0 * h + 14.0 * T * v1 - 2.0 * T * T * a1) / (2.0 * T * T * T * T);
  const Xyza c5 = (12.0 * h - 6.0 * T * v1 + T * T * a1) / (2.0 * T * T * T * T * T);
  CartesianSample s;
  s.position = p0 + t * t * t * (c3 + t * (c4 + t * c5));
  s.velocity = t * t * (3.0 * c3 + t * (4.0 * c4 + t * 5.0 * c5));
  s.acceleration = t * (6.0 * c3 + t * (12.0 * c4 + t * 20.0 * c5));
  return s;
}

}  // namespace

RetimedReference::RetimedReference(const Trajectory& trajectory, double dt)
    : trajectory_(&trajectory), dt_(dt) {
  if (!(dt > 0)) throw std::invalid_argument("RetimedReference: dt must be > 0");
  resumes_.reserve(64);
}

void RetimedReference::resume(long long pause, long long resume, long long reentry_cycles,
                              const Xyza& from) {
  if (pause < 0 || pause > resume)
    throw std::invalid_argument("resume: paused at cycle " + std::to_string(pause) +
                                ", after the resume at " + std::to_string(resume));
  if (reentry_cycles < 1) throw std::invalid_argument("resume: a re-entry needs a cycle or more");
  if (!resumes_.empty() && resume <= resumes_.back().resume)
    throw std::invalid_argument("resume: cycle " + std::to_string(resume) +
                                " is not after the previous resume's " +
                                std::to_string(resumes_.back().resume));
  if (!from.allFinite())
    throw std::invalid_argument("resume: the pose to re-enter from is not finite");
  // The last standstill at or before the pause (every built-in trajectory starts at rest): the
  // first slow sample back from it, then back to where the speed is least (the rest itself, not
  // a sample a few cycles into the motion: the re-entry would overshoot by what is left).
  auto speed = [&](long long k) { return sample(k).velocity.norm(); };
  long long target = pause;
  while (target > 0 && speed(target) >= kStandstillSpeed) --target;
  while (target > 0 && speed(target - 1) < speed(target)) --target;
  resumes_.push_back({target, resume, reentry_cycles, from, sample(target)});
}

CartesianSample RetimedReference::sample(long long k) const noexcept {
  CartesianSample s = sample_of(segment(), k);
  s.time_s = static_cast<double>(k) * dt_;
  return s;
}

CartesianSample RetimedReference::sample_of(int segment, long long k) const noexcept {
  // Back through the segments to the one that holds k (the depth is the number of resumes).
  while (segment > 0) {
    const Resume& r = resumes_[segment - 1];
    if (k < r.resume) {
      --segment;
      continue;
    }
    if (k < r.resume + r.reentry)
      return reentry(r.from, r.target, static_cast<double>(k - r.resume) * dt_,
                     static_cast<double>(r.reentry) * dt_);
    k = r.target_cycle + (k - r.resume - r.reentry);
    --segment;
  }
  return trajectory_->sample(static_cast<double>(k) * dt_);
}

}  // namespace pkm::trajectory
