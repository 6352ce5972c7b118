#pragma once
// The run's reference as the plant's cycles see it, re-timed by the supervisor's resumes: a stop
// pauses the motion, a reset re-enters it from where the robot stands. Cycle k → one reference
// sample (Xd, Ẋd, Ẍd as trajectory offsets from home).
//
// Segment 0 is the trajectory itself at t = k·dt. Segment n (the n-th resume: the controller
// stopped driving at cycle P, the reference drives again from cycle R, a re-entry of N cycles
// starting at rest at the pose X0) is, from segment n − 1 = S, with P0 ≤ P the last standstill
// of S at or before P (the start of the motion the stop interrupted):
//   k <  R          S(k)                                (the past, unchanged)
//   R ≤ k < R + N   a quintic from (X0, 0, 0) at R to (S(P0), Ṡ(P0), S̈(P0)) at R + N
//   k ≥ R + N       S(P0 + k − R − N)                   (the interrupted motion, from its start)
// The re-entry runs between two standstills: it never overshoots (a quintic onto a point in
// motion backs away from it first to build up speed: measured, 25 mm below the Delta's
// workspace), and the reference is C² from the standstill on. The run keeps its length: what
// does not fit before its end is not played.
#include <vector>

#include "pkm/trajectory/trajectory.h"
#include "pkm/types.h"

namespace pkm::trajectory {

class RetimedReference {
 public:
  /// `trajectory` must outlive this; `dt` the control period (s, > 0).
  RetimedReference(const Trajectory& trajectory, double dt);

  /// Below this speed (m/s, rad/s) a sample is a standstill.
  static constexpr double kStandstillSpeed = 1e-3;

  /// The next segment. Throws std::invalid_argument when pause > resume, reentry_cycles < 1,
  /// the resume is not after the previous one, or `from` is not finite.
  void resume(long long pause, long long resume, long long reentry_cycles, const Xyza& from);
  /// The newest segment (0 before any resume).
  int segment() const noexcept { return static_cast<int>(resumes_.size()); }
  /// The sample that drives cycle k (time_s = k·dt). No allocation.
  CartesianSample sample(long long k) const noexcept;
  /// Where the newest segment re-enters its predecessor (P0 above; −1 before any resume).
  long long reentry_target() const noexcept {
    return resumes_.empty() ? -1 : resumes_.back().target_cycle;
  }

 private:
  struct Resume {
    long long target_cycle, resume, reentry;  // P0, R, N
    Xyza from;
    CartesianSample target;  // the previous segment's sample at P0
  };
  CartesianSample sample_of(int segment, long long k) const noexcept;

  const Trajectory* trajectory_;
  double dt_;
  std::vector<Resume> resumes_;
};

}  // namespace pkm::trajectory
