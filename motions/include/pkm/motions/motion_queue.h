#pragma once
// The reference of a cell that stays up: holding a pose, then following the goals an application
// sends — one timeline of cycles k (time k·dt) that the trajectory node streams ahead of the
// plant. What is already streamed never changes: every change takes effect from the first
// cycle not yet streamed (`earliest_k`) or later, and starts from the reference there — its pose,
// velocity and acceleration (trajectory::GoalPath) — so no change steps the reference.
//
//   submit(queued)   after the last goal's end (at rest), or at earliest_k when idle
//   submit(replace)  from a chosen cycle ≥ earliest_k: the goal running then and every queued
//                    one are replaced; the new path is blended from the running reference
//   cancel           a smooth stop to rest from earliest_k (trajectory::stop_path); every goal not
//                    done is cancelled
//   abort            the cell stopped (the supervisor's stop) at cycle k: every goal not done by
//                    then is aborted; the reference is the supervisor's concern until
//   restart          a reset: from cycle k the reference holds the pose the robot was reset at
//
// A goal is taken only if its whole path stays inside the robot's workspace box (the one the
// supervisor trips at, less a margin for the tracking error) and passes
// references::check_feasibility on the robot's model (reachable, conditioned, within the
// transmission, effort and velocity limits); a refused goal changes nothing. A goal's state at
// cycle k follows from the timeline (queued before its start, active, succeeded at its end — or
// replaced/cancelled from the cycle that ended it).
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "pkm/references/joint_reference.h"
#include "pkm/robots/parallel_robot.h"
#include "pkm/trajectory/goal_path.h"

namespace pkm::motions {

enum class GoalState { kQueued, kActive, kSucceeded, kReplaced, kCanceled, kAborted };
std::string_view to_string(GoalState state) noexcept;

struct Goal {
  std::uint64_t id = 0;  ///< the application's; unique among the goals the queue holds
  std::vector<trajectory::GoalPoint> points;
  bool replace = false;        ///< replace what runs at replace_at_k (else: queue after the last)
  long long replace_at_k = 0;  ///< raised to earliest_k when earlier
};

/// How close to the workspace box's faces a goal's path may come: the robot follows its
/// reference within a fraction of a millimetre (RMSE_T ≈ 0.1 mm on the thesis's motions), and
/// the supervisor trips at the box itself.
constexpr double kWorkspaceMarginM = 0.002;
constexpr double kWorkspaceMarginRad = 0.01;

/// What the queue said to a goal or a cancel.
struct Decision {
  bool accepted = false;
  std::string reason;                  ///< refused: why, naming the point or the limit
  long long start_k = -1, end_k = -1;  ///< accepted: its first cycle, and the cycle it is at rest
  references::FeasibilityReport feasibility;
};

struct GoalProgress {
  std::uint64_t id = 0;
  GoalState state = GoalState::kQueued;
  long long start_k = 0, end_k = 0;  ///< planned; a replaced or cancelled goal ended at end_k
  double fraction = 0;               ///< of its planned cycles run, 0 … 1
};

class MotionQueue {
 public:
  /// Holding `hold` (an offset from home, at rest) from cycle 0, on `robot` with the dynamic
  /// parameters `phi` the feasibility check uses, at `rate_hz`.
  MotionQueue(robots::ParallelRobot robot, ParameterVector phi, double rate_hz,
              references::FeasibilityLimits limits = {}, Xyza hold = Xyza::Zero());

  Decision submit(const Goal& goal, long long earliest_k);
  /// A stop to rest within `bounds` from earliest_k; always taken (a stop is never refused: its
  /// feasibility is reported in the decision, and the supervisor guards what it cannot promise).
  Decision cancel(long long earliest_k, const trajectory::MotionBounds& bounds);
  /// The cell stopped at cycle k: every goal not done by then ends there, aborted.
  void abort(long long k);
  /// From cycle k on, hold `at_rest` (an offset from home): a reset re-enters from there. Every
  /// goal not done by k is aborted.
  void restart(long long k, const Xyza& at_rest);

  /// The reference at cycle k: real-time safe (no allocation; binary search over the pieces).
  trajectory::CartesianSample sample(long long k) const noexcept;
  /// The cycle from which the reference is at rest for good (no motion planned from there).
  long long rest_from_k() const noexcept;
  /// Every goal the queue holds, as of cycle k.
  std::vector<GoalProgress> progress(long long k) const;
  /// Forgets the goals and pieces done before cycle k (their states reported): memory stays
  /// flat however many goals a cell takes. The reference from k on is unchanged.
  void forget_before(long long k);
  std::size_t pieces() const noexcept { return pieces_.size(); }
  const robots::ParallelRobot& robot() const noexcept { return robot_; }

 private:
  struct Piece {
    long long start_k = 0, end_k = 0;  // [start, end): moving; from end_k at rest
    std::shared_ptr<const trajectory::GoalPath> path;
  };
  struct GoalRecord {
    std::uint64_t id = 0;
    long long start_k = 0, end_k = 0;  // as planned
    long long cut_k = -1;              // replaced or cancelled from this cycle on (−1: not)
    GoalState cut_as = GoalState::kSucceeded;
    GoalProgress at(long long k) const;
  };
  Decision take(std::shared_ptr<const trajectory::GoalPath> path, long long start_k, bool check);
  std::string outside_workspace(const trajectory::GoalPath& path) const;
  void cut_at(long long k, GoalState why);
  const Piece* piece_at(long long k) const noexcept;

  robots::ParallelRobot robot_;
  ParameterVector phi_;
  double rate_hz_, dt_;
  references::FeasibilityLimits limits_;
  trajectory::CartesianSample hold_;  // before the first piece
  std::vector<Piece> pieces_;         // in time order, not overlapping
  std::vector<GoalRecord> goals_;     // in time order
};

}  // namespace pkm::motions
