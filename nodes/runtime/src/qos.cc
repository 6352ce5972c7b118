#include "pkm/runtime/qos.h"

#include <algorithm>

namespace pkm::runtime {

std::string_view to_string(TopicKind kind) noexcept {
  switch (kind) {
    case TopicKind::kState:
      return "state";
    case TopicKind::kSetpoint:
      return "setpoint";
    case TopicKind::kEffort:
      return "effort";
    case TopicKind::kCommand:
      return "command";
    case TopicKind::kStatus:
      return "status";
    case TopicKind::kEvent:
      return "event";
    case TopicKind::kRequest:
      return "request";
    case TopicKind::kReply:
      return "reply";
  }
  return "unknown";
}

TopicQos qos_for(TopicKind kind, double period_s) {
  // Loop topics: a missed deadline is two periods without a sample; liveliness (a dead writer)
  // is declared after 50 periods, but never below 20 ms so scheduling jitter is not a death.
  const double deadline = 2.0 * period_s;
  const double lease = std::max(0.02, 50.0 * period_s);
  switch (kind) {
    case TopicKind::kState:
      return {Reliability::kBestEffort, Durability::kVolatile, 1, deadline, lease};
    case TopicKind::kSetpoint:
      // Streamed ahead (at most kSetpointWindow samples ahead of the plant): a controller that
      // joins late gets the backlog; the depth is twice the window so nothing a reader still
      // needs is ever overwritten.
      return {Reliability::kReliable, Durability::kTransientLocal, 2 * kSetpointWindow, 0.0, 0.0};
    case TopicKind::kEffort:
    case TopicKind::kCommand:
      return {Reliability::kReliable, Durability::kVolatile, 1, deadline, lease};
    case TopicKind::kStatus:
      return {Reliability::kReliable, Durability::kTransientLocal, 1, 0.0, 0.0};
    case TopicKind::kEvent:
      return {Reliability::kReliable, Durability::kTransientLocal, 1000, 0.0, 0.0};
    case TopicKind::kRequest:
    case TopicKind::kReply:
      return {Reliability::kReliable, Durability::kVolatile, 0, 0.0, 0.0};
  }
  return {};
}

}  // namespace pkm::runtime
