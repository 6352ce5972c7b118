#include "goal_desk.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace pkm::cell {
namespace {

msg::GoalState to_msg(motions::GoalState s) {
  switch (s) {
    case motions::GoalState::kQueued:
      return msg::GOAL_QUEUED;
    case motions::GoalState::kActive:
      return msg::GOAL_ACTIVE;
    case motions::GoalState::kSucceeded:
      return msg::GOAL_SUCCEEDED;
    case motions::GoalState::kReplaced:
      return msg::GOAL_REPLACED;
    case motions::GoalState::kCanceled:
      return msg::GOAL_CANCELED;
    case motions::GoalState::kAborted:
      return msg::GOAL_ABORTED;
  }
  return msg::GOAL_REFUSED;
}

trajectory::MotionBounds bounds_of(const msg::GoalPoint& p) {
  trajectory::MotionBounds b;
  b.velocity = p.max_velocity();
  b.acceleration = p.max_acceleration();
  b.jerk = p.max_jerk();
  b.angular_velocity = p.max_angular_velocity();
  b.angular_acceleration = p.max_angular_acceleration();
  b.angular_jerk = p.max_angular_jerk();
  return b;
}

// A cancel's bounds: those it names (points[0], when it has one), the others those of a firm stop
// the thesis's robots all make (2 m/s², 50 m/s³; 5 rad/s², 100 rad/s³), well inside the efforts
// a controlled stop may use.
trajectory::MotionBounds stop_bounds(const msg::MotionGoal& cancel) {
  trajectory::MotionBounds b;
  b.acceleration = 2, b.jerk = 50, b.angular_acceleration = 5, b.angular_jerk = 100;
  if (cancel.count() == 0) return b;
  const auto& p = cancel.points()[0];
  if (p.max_acceleration() > 0) b.acceleration = p.max_acceleration();
  if (p.max_jerk() > 0) b.jerk = p.max_jerk();
  if (p.max_angular_acceleration() > 0) b.angular_acceleration = p.max_angular_acceleration();
  if (p.max_angular_jerk() > 0) b.angular_jerk = p.max_angular_jerk();
  return b;
}

}  // namespace

std::vector<trajectory::GoalPoint> goal_points(const msg::MotionGoal& goal,
                                               const robots::ParallelRobot& robot,
                                               const PoseVector& from) {
  const std::uint32_t count = std::min<std::uint32_t>(goal.count(), msg::MAX_GOAL_POINTS);
  if (goal.space() == msg::GOAL_JOINT_SPACE) {
    std::vector<motions::JointGoalPoint> joints;
    for (std::uint32_t i = 0; i < count; ++i) {
      const auto& p = goal.points()[i];
      JointVector q(robot.num_actuators());
      for (int j = 0; j < q.size(); ++j) q[j] = p.joints()[static_cast<std::size_t>(j)];
      joints.push_back({q, p.duration_s(), bounds_of(p)});
    }
    return motions::task_space_points(robot, joints, from);
  }
  std::vector<trajectory::GoalPoint> points;
  for (std::uint32_t i = 0; i < count; ++i) {
    const auto& p = goal.points()[i];
    trajectory::GoalPoint g;
    for (int a = 0; a < 4; ++a) g.offset[a] = p.offset()[a];
    g.duration_s = p.duration_s();
    g.bounds = bounds_of(p);
    points.push_back(g);
  }
  return points;
}

double GoalDesk::QueueReference::duration_s() const {
  return std::numeric_limits<double>::infinity();
}

trajectory::CartesianSample GoalDesk::QueueReference::sample(double time_s) const noexcept {
  auto s = queue_.sample(std::isfinite(time_s) ? std::llround(time_s / dt_) : 0);
  s.time_s = time_s;
  return s;
}

GoalDesk::GoalDesk(const robots::ParallelRobot& robot, ParameterVector phi, double rate_hz,
                   std::uint64_t robot_id)
    : queue_(robot, std::move(phi), rate_hz),
      reference_(queue_, 1.0 / rate_hz),
      robot_id_(robot_id) {}

msg::GoalStatus GoalDesk::refused(const msg::MotionGoal& goal, const std::string& why,
                                  std::int64_t now_ns) const {
  msg::GoalStatus s;
  s.robot_id(robot_id_);
  s.goal_id(goal.goal_id());
  s.client(goal.client());
  s.state(msg::GOAL_REFUSED);
  s.stamp_ns(now_ns);
  s.reason(why.substr(0, 256));
  return s;
}

msg::GoalStatus GoalDesk::status_of(const Held& h, const motions::GoalProgress& p,
                                    std::int64_t now_ns) const {
  msg::GoalStatus s;
  s.robot_id(robot_id_);
  s.goal_id(h.goal_id);
  s.client(h.client);
  s.state(to_msg(p.state));
  s.start_seq(static_cast<std::uint64_t>(p.start_k));
  s.end_seq(static_cast<std::uint64_t>(p.end_k));
  s.fraction(p.fraction);
  s.stamp_ns(now_ns);
  if (p.state == motions::GoalState::kAborted) s.reason(stop_.substr(0, 255));
  return s;
}

void GoalDesk::stopped(long long k, const std::string& why) {
  queue_.abort(k);
  stop_ = why.empty() ? "the cell stopped" : why;
  stopped_ = true;
}

void GoalDesk::reset(long long k, const Xyza& at_rest) {
  queue_.restart(k, at_rest);
  stopped_ = false;
}

const msg::GoalStatus* GoalDesk::answered(const msg::MotionGoal& goal) const {
  for (const auto& s : answers_)
    if (s.goal_id() == goal.goal_id() && s.client() == goal.client()) return &s;
  return nullptr;
}

void GoalDesk::note(const msg::GoalStatus& s) {
  for (auto& a : answers_)
    if (a.goal_id() == s.goal_id() && a.client() == s.client()) {
      a = s;
      return;
    }
  answers_.push_back(s);
  if (answers_.size() > kRememberedGoals) answers_.pop_front();
}

msg::GoalStatus GoalDesk::take(const msg::MotionGoal& goal, long long earliest_k,
                               std::int64_t now_ns) {
  if (goal.robot_id() != robot_id_) return refused(goal, "a goal for another robot", now_ns);
  // A goal sent again (a client that had no answer yet): its latest status, nothing taken twice.
  if (const auto* seen = answered(goal)) {
    auto again = *seen;
    again.stamp_ns(now_ns);
    return again;
  }
  const auto answer = decide(goal, earliest_k, now_ns);
  note(answer);
  return answer;
}

msg::GoalStatus GoalDesk::decide(const msg::MotionGoal& goal, long long earliest_k,
                                 std::int64_t now_ns) {
  if (stopped_) return refused(goal, "the cell is stopped (" + stop_ + "): reset it first", now_ns);
  if (goal.kind() == msg::GOAL_CANCEL) {
    const auto d = queue_.cancel(earliest_k, stop_bounds(goal));
    if (!d.accepted) return refused(goal, d.reason, now_ns);
    // The cancel itself is done once its stop is planned; the goals it ends are reported.
    Held h{goal.client().c_str(), goal.goal_id(), motions::GoalState::kSucceeded};
    return status_of(h, {0, motions::GoalState::kSucceeded, d.start_k, d.end_k, 1.0}, now_ns);
  }
  if (goal.count() < 1 || goal.count() > msg::MAX_GOAL_POINTS)
    return refused(goal,
                   "expected 1 to " + std::to_string(msg::MAX_GOAL_POINTS) + " way-points, got " +
                       std::to_string(goal.count()),
                   now_ns);
  motions::Goal g;
  g.id = next_id_++;
  try {
    g.points = goal_points(goal, queue_.robot(),
                           queue_.robot().pose_from_offset(queue_.sample(earliest_k).position));
  } catch (const std::invalid_argument& e) {
    return refused(goal, e.what(), now_ns);
  }
  g.replace = goal.kind() == msg::GOAL_REPLACE;
  g.replace_at_k = static_cast<long long>(
      std::min<std::uint64_t>(goal.replace_at_seq(), std::numeric_limits<long long>::max()));
  const auto d = queue_.submit(g, earliest_k);
  if (!d.accepted) return refused(goal, d.reason, now_ns);
  Held& h = goals_[g.id] = {goal.client().c_str(), goal.goal_id(), motions::GoalState::kQueued};
  return status_of(h, {g.id, motions::GoalState::kQueued, d.start_k, d.end_k, 0.0}, now_ns);
}

void GoalDesk::forget_before(long long k) {
  queue_.forget_before(k);
  std::map<std::uint64_t, Held> kept;
  for (const auto& p : queue_.progress(k))
    if (auto it = goals_.find(p.id); it != goals_.end()) kept.insert(*it);
  goals_.swap(kept);
}

}  // namespace pkm::cell
