#pragma once
// The trajectory node's goal desk, without DDS: an open-ended cell's reference is a
// motions::MotionQueue; the desk turns each msg::MotionGoal into a goal, a replacement or a
// cancel on it, answers with a msg::GoalStatus (refused with the reason, or queued), and reports
// every change of a goal's state as the plant's cycles pass (active, succeeded, replaced,
// canceled). Its reference() is what TrajectoryStream streams. Pure: no participant.
#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <utility>

#include <pkm/msg/pkm_msgs.h>

#include "pkm/motions/joint_goal.h"
#include "pkm/motions/motion_queue.h"
#include "pkm/trajectory/trajectory.h"

namespace pkm::cell {

class GoalDesk {
 public:
  /// Goals for robot `robot_id` (`robot` with `phi`: the feasibility check's model) at `rate_hz`.
  GoalDesk(const robots::ParallelRobot& robot, ParameterVector phi, double rate_hz,
           std::uint64_t robot_id);
  GoalDesk(const GoalDesk&) = delete;
  GoalDesk& operator=(const GoalDesk&) = delete;

  /// Takes `goal` from the first cycle not yet streamed (`earliest_k`) on; the answer. A goal
  /// this desk answered before (the same client and goal id: sent again by a client that heard
  /// nothing yet) is answered with its latest status and not taken again.
  msg::GoalStatus take(const msg::MotionGoal& goal, long long earliest_k, std::int64_t now_ns);
  /// The supervisor stopped the cell at cycle `k` (`why`: its event's text): every goal not done
  /// then is aborted, and goals are refused until the reset.
  void stopped(long long k, const std::string& why);
  /// A reset re-enters the reference from cycle `k`: held at `at_rest` (where the robot stands,
  /// an offset from home) until the next goal.
  void reset(long long k, const Xyza& at_rest);
  bool is_stopped() const { return stopped_; }
  /// Every goal whose state changed by the plant's cycle `k`, to `write` (a GoalStatus each);
  /// then forgets the goals that ended.
  template <class Write>
  void report(long long k, std::int64_t now_ns, Write&& write) {
    for (const auto& p : queue_.progress(k)) {
      auto it = goals_.find(p.id);
      if (it == goals_.end() || it->second.reported == p.state) continue;
      it->second.reported = p.state;
      const auto s = status_of(it->second, p, now_ns);
      note(s);
      write(s);
    }
    forget_before(k);
  }
  /// The reference to stream: the queue's samples by cycle (time k·dt).
  const trajectory::Trajectory& reference() const { return reference_; }
  const motions::MotionQueue& queue() const { return queue_; }

 private:
  struct Held {
    std::string client;
    std::uint64_t goal_id = 0;
    motions::GoalState reported = motions::GoalState::kQueued;
  };
  // The queue as a Trajectory of time k·dt (what TrajectoryStream samples).
  class QueueReference final : public trajectory::Trajectory {
   public:
    QueueReference(const motions::MotionQueue& q, double dt) : queue_(q), dt_(dt) {}
    double duration_s() const override;
    trajectory::CartesianSample sample(double time_s) const noexcept override;
    std::string_view name() const override { return "goals"; }
    std::vector<Xyza> key_points() const override { return {Xyza::Zero()}; }

   private:
    const motions::MotionQueue& queue_;
    double dt_;
  };
  msg::GoalStatus status_of(const Held& h, const motions::GoalProgress& p,
                            std::int64_t now_ns) const;
  msg::GoalStatus refused(const msg::MotionGoal& goal, const std::string& why,
                          std::int64_t now_ns) const;
  msg::GoalStatus decide(const msg::MotionGoal& goal, long long earliest_k, std::int64_t now_ns);
  const msg::GoalStatus* answered(const msg::MotionGoal& goal) const;
  void note(const msg::GoalStatus& s);  // the latest status of its goal
  void forget_before(long long k);

  motions::MotionQueue queue_;
  QueueReference reference_;
  std::uint64_t robot_id_;
  std::uint64_t next_id_ = 1;            // the queue's own ids: (client, goal_id) → one each
  std::map<std::uint64_t, Held> goals_;  // by the queue's id
  // The latest status of the last goals answered, for a goal sent again: bounded, so memory
  // stays flat (a client resends within a second; 1 024 goals are minutes of a busy cell).
  static constexpr std::size_t kRememberedGoals = 1024;
  std::deque<msg::GoalStatus> answers_;
  bool stopped_ = false;
  std::string stop_;  // the stop's text, for the goals it aborted and those refused since
};

/// A message's way-points as the queue takes them (count checked by the caller): a joint-space
/// goal's by `robot`'s forward geometry from pose `from` (motions/joint_goal.h), which throws
/// std::invalid_argument naming the point it cannot place.
std::vector<trajectory::GoalPoint> goal_points(const msg::MotionGoal& goal,
                                               const robots::ParallelRobot& robot,
                                               const PoseVector& from);

}  // namespace pkm::cell
