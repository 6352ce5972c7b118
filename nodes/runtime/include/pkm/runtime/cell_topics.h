#pragma once
// The topics of a cell, one table: name under the cell's prefix, QoS row, message type. For the
// tools that take any topic by name (`pkmctl echo`); the nodes name their own.
#include <cstdint>
#include <string_view>
#include <type_traits>

#include <pkm/msg/pkm_msgs.h>

#include "pkm/runtime/qos.h"

namespace pkm::runtime {

/// The robot_id of every message about robot `robot` (its name in the scenario) in the cell of
/// topic prefix `prefix` (FNV-1a of prefix + robot): what a goal, a state or an effort names so
/// that a cell takes only its own robot's.
inline std::uint64_t robot_id(std::string_view robot, std::string_view prefix) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::string_view part : {prefix, robot})
    for (char c : part) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  return h;
}

/// Calls `f(std::type_identity<Msg>{}, name, kind)` for every topic of a cell, in loop order.
template <class F>
void for_each_cell_topic(F&& f) {
  f(std::type_identity<msg::JointState>{}, std::string_view("state"), TopicKind::kState);
  f(std::type_identity<msg::SetpointBatch>{}, std::string_view("setpoint"), TopicKind::kSetpoint);
  f(std::type_identity<msg::Effort>{}, std::string_view("effort"), TopicKind::kEffort);
  f(std::type_identity<msg::Command>{}, std::string_view("command"), TopicKind::kCommand);
  f(std::type_identity<msg::NodeStatus>{}, std::string_view("status"), TopicKind::kStatus);
  f(std::type_identity<msg::Event>{}, std::string_view("events"), TopicKind::kEvent);
  f(std::type_identity<msg::Rejection>{}, std::string_view("rejections"), TopicKind::kRejection);
  f(std::type_identity<msg::RunResult>{}, std::string_view("result"), TopicKind::kResult);
  f(std::type_identity<msg::Resume>{}, std::string_view("resume"), TopicKind::kResume);
  f(std::type_identity<msg::ActiveController>{}, std::string_view("active"), TopicKind::kActive);
  f(std::type_identity<msg::Request>{}, std::string_view("request"), TopicKind::kRequest);
  f(std::type_identity<msg::Reply>{}, std::string_view("reply"), TopicKind::kReply);
  f(std::type_identity<msg::MotionGoal>{}, std::string_view("goal"), TopicKind::kGoal);
  f(std::type_identity<msg::GoalStatus>{}, std::string_view("goal_status"), TopicKind::kGoalStatus);
}

}  // namespace pkm::runtime
