#include "pkm/client/motion_client.h"

#include <unistd.h>

#include <algorithm>
#include <string_view>

#include "pkm/runtime/cell_topics.h"

namespace pkm::client {
namespace {

using Clock = std::chrono::steady_clock;

runtime::ParticipantConfig participant_config(const CellAddress& cell, const std::string& name) {
  runtime::ParticipantConfig c;
  c.node_name = name;
  c.profile_file = cell.profile_file;
  c.profile_xml = cell.profile_xml;
  c.domain_id = cell.domain;
  c.topic_prefix = cell.prefix;
  c.backend = cell.backend;
  c.security = cell.security;
  return c;
}

// A queued goal of `count` way-points in `space`, each timed by `timing` and placed by
// `place(i, point)`. More than MAX_GOAL_POINTS: the count says so, and the cell refuses it
// naming the limit.
template <class Place>
msg::MotionGoal queued_goal(msg::GoalSpace space, std::size_t count, const Timing& timing,
                            Place&& place) {
  msg::MotionGoal g;
  g.kind(msg::GOAL_QUEUE);
  g.space(space);
  for (std::size_t i = 0; i < std::min<std::size_t>(count, msg::MAX_GOAL_POINTS); ++i) {
    auto p = timed_point(timing);
    place(i, p);
    g.points()[i] = p;
  }
  g.count(static_cast<std::uint32_t>(count));
  return g;
}

}  // namespace

msg::GoalPoint timed_point(const Timing& t) {
  msg::GoalPoint p;
  p.duration_s(t.duration_s);
  p.max_velocity(t.max_velocity);
  p.max_acceleration(t.max_acceleration);
  p.max_jerk(t.max_jerk);
  return p;
}

const char* to_string(msg::GoalState state) noexcept {
  switch (state) {
    case msg::GOAL_REFUSED:
      return "refused";
    case msg::GOAL_QUEUED:
      return "queued";
    case msg::GOAL_ACTIVE:
      return "active";
    case msg::GOAL_SUCCEEDED:
      return "succeeded";
    case msg::GOAL_REPLACED:
      return "replaced";
    case msg::GOAL_CANCELED:
      return "canceled";
    case msg::GOAL_ABORTED:
      return "aborted";
  }
  return "unknown";
}

bool is_final(msg::GoalState s) noexcept {
  return s == msg::GOAL_REFUSED || s == msg::GOAL_SUCCEEDED || s == msg::GOAL_REPLACED ||
         s == msg::GOAL_CANCELED || s == msg::GOAL_ABORTED;
}

MotionClient::MotionClient(const CellAddress& cell, const std::string& name)
    : MotionClient(participant_config(cell, name), cell.robot) {}

MotionClient::MotionClient(runtime::ParticipantConfig participant, const std::string& robot)
    : participant_(participant),
      goals_(participant_, "goal", runtime::TopicKind::kGoal),
      statuses_(participant_, "goal_status", runtime::TopicKind::kGoalStatus),
      client_(participant.node_name + "-" + std::to_string(getpid())),
      robot_id_(runtime::robot_id(robot, participant.topic_prefix)),
      // Unique across this client's restarts: goals are told apart by (client, goal id).
      next_goal_id_(static_cast<std::uint64_t>(std::chrono::system_clock::now().time_since_epoch() /
                                               std::chrono::microseconds(1))) {
  loop_.watch(goals_);
  loop_.watch(statuses_);
}

bool MotionClient::connect(std::chrono::milliseconds timeout, int goal_readers) {
  const auto give_up = Clock::now() + timeout;
  while (goals_.core().matched() < goal_readers || statuses_.core().matched() < 1) {
    if (Clock::now() >= give_up) return false;
    loop_.wait(std::chrono::milliseconds(20));
    (void)loop_.drain_events();
  }
  return true;
}

msg::MotionGoal MotionClient::move_to(const std::vector<Xyza>& offsets, const Timing& timing) {
  return queued_goal(msg::GOAL_TASK_SPACE, offsets.size(), timing,
                     [&](std::size_t i, msg::GoalPoint& p) {
                       p.offset({offsets[i][0], offsets[i][1], offsets[i][2], offsets[i][3]});
                     });
}

msg::MotionGoal MotionClient::move_joints(const std::vector<std::vector<double>>& points,
                                          const Timing& timing) {
  return queued_goal(msg::GOAL_JOINT_SPACE, points.size(), timing,
                     [&](std::size_t i, msg::GoalPoint& p) {
                       for (std::size_t j = 0; j < points[i].size() && j < msg::MAX_ACTUATORS; ++j)
                         p.joints()[j] = points[i][j];
                     });
}

msg::MotionGoal MotionClient::replacing(msg::MotionGoal goal, std::uint64_t at_cycle) {
  goal.kind(msg::GOAL_REPLACE);
  goal.replace_at_seq(at_cycle);
  return goal;
}

msg::MotionGoal MotionClient::cancel(double max_acceleration, double max_jerk) {
  msg::MotionGoal g;
  g.kind(msg::GOAL_CANCEL);
  if (max_acceleration > 0 || max_jerk > 0) {
    g.points()[0].max_acceleration(max_acceleration);
    g.points()[0].max_jerk(max_jerk);
    g.count(1);
  }
  return g;
}

std::uint64_t MotionClient::send(msg::MotionGoal goal) {
  goal.robot_id(robot_id_);
  goal.client(client_);
  if (goal.goal_id() == 0) goal.goal_id(next_goal_id_++);
  if (!goals_.write(goal))
    throw runtime::RuntimeError("goal " + std::to_string(goal.goal_id()) + ": DDS did not take it");
  unanswered_.push_back({goal, Clock::now()});
  return goal.goal_id();
}

bool MotionClient::ours(const msg::GoalStatus& s) const {
  return s.robot_id() == robot_id_ && std::string_view(s.client().c_str()) == client_;
}

void MotionClient::take_statuses() {
  (void)loop_.drain_events();
  for (msg::GoalStatus s; statuses_.take(s);) {
    if (!ours(s)) continue;
    pending_.push_back(s);
    std::erase_if(unanswered_,
                  [&](const Unanswered& u) { return u.goal.goal_id() == s.goal_id(); });
  }
  resend_unanswered();
}

void MotionClient::resend_unanswered() {
  const auto now = Clock::now();
  for (auto& u : unanswered_)
    if (now - u.sent >= kResendAfter && goals_.write(u.goal)) u.sent = now;
}

std::optional<msg::GoalStatus> MotionClient::next_status(std::chrono::milliseconds timeout) {
  const auto give_up = Clock::now() + timeout;
  for (;;) {
    take_statuses();
    if (!pending_.empty()) {
      auto s = pending_.front();
      pending_.pop_front();
      return s;
    }
    const auto left = give_up - Clock::now();
    if (left <= Clock::duration::zero()) return std::nullopt;
    loop_.wait(std::min<Clock::duration>(left, std::chrono::milliseconds(20)));
  }
}

std::optional<msg::GoalStatus> MotionClient::wait(
    std::uint64_t id, std::chrono::milliseconds timeout,
    const std::function<void(const msg::GoalStatus&)>& on_status) {
  const auto give_up = Clock::now() + timeout;
  for (;;) {
    take_statuses();
    for (auto it = pending_.begin(); it != pending_.end();) {
      if (it->goal_id() != id) {
        ++it;
        continue;
      }
      const auto s = *it;
      it = pending_.erase(it);
      if (on_status) on_status(s);
      if (is_final(s.state())) return s;
    }
    const auto left = give_up - Clock::now();
    if (left <= Clock::duration::zero()) return std::nullopt;
    loop_.wait(std::min<Clock::duration>(left, std::chrono::milliseconds(20)));
  }
}

}  // namespace pkm::client
