#include "pkm/runtime/qos.h"

#include <algorithm>

#include <pkm/msg/pkm_msgs.h>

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
    case TopicKind::kRejection:
      return "rejection";
    case TopicKind::kResult:
      return "result";
    case TopicKind::kResume:
      return "resume";
    case TopicKind::kActive:
      return "active";
    case TopicKind::kRequest:
      return "request";
    case TopicKind::kReply:
      return "reply";
    case TopicKind::kGoal:
      return "goal";
    case TopicKind::kGoalStatus:
      return "goal_status";
  }
  return "unknown";
}

TopicQos qos_for(TopicKind kind, double period_s) {
  // Loop topics: a missed deadline is two periods without a sample (the fast watchdog; readers
  // may request a longer one). Liveliness is the slow backup for a dead process: Fast DDS 2.9
  // lets an AUTOMATIC lease lapse when the writer stops writing (measured: a supervisor waiting
  // for a dead controller's efforts lost its own command liveliness after one lease), so the
  // lease must outlast the DEADLINE-based reactions it backs up: 200 periods, at least 0.2 s.
  const double deadline = 2.0 * period_s;
  const double lease = std::max(0.2, 200.0 * period_s);
  switch (kind) {
    case TopicKind::kState:
      return {Reliability::kBestEffort, Durability::kVolatile, 1, deadline, lease};
    case TopicKind::kSetpoint:
      // Streamed ahead (at most kSetpointWindow setpoints ahead of the plant, in batches of
      // MAX_SETPOINT_BATCH): a controller that joins late gets the backlog; the depth (in
      // batches) holds twice the window so nothing a reader still needs is ever overwritten.
      return {Reliability::kReliable, Durability::kTransientLocal,
              2 * kSetpointWindow / msg::MAX_SETPOINT_BATCH + 2, 0.0, 0.0};
    case TopicKind::kEffort:
    case TopicKind::kCommand:
      // Reliable (latest sample): best effort made lockstep ~1.3× faster, but on this VM the
      // logger then lost up to 40 % of the efforts when a vCPU stalled (its socket buffer
      // overflows; nothing repairs it), and the recording is the run's record.
      return {Reliability::kReliable, Durability::kVolatile, 1, deadline, lease};
    case TopicKind::kStatus:
      // Every node writes one topic (unkeyed: one instance): with depth 1, a reader that takes
      // every 20 ms kept whichever status came last, and the trajectory lost the plant's
      // progress for seconds (measured: 0.2 s, then 0.6, 1, 2, 3.8 s apart) and fell behind it.
      return {Reliability::kReliable, Durability::kTransientLocal, 32, 0.0, 0.0};
    case TopicKind::kResult:
    case TopicKind::kResume:
    case TopicKind::kActive:
      return {Reliability::kReliable, Durability::kTransientLocal, 1, 0.0, 0.0};
    case TopicKind::kEvent:
      return {Reliability::kReliable, Durability::kTransientLocal, 1000, 0.0, 0.0};
    case TopicKind::kRejection:
      // One sample per effort not forwarded, up to one per cycle: keep-last, so the supervisor's
      // write never blocks on a slow logger, and deep enough (seconds at 10 kHz) that a logger
      // taking every 20 ms never loses one.
      return {Reliability::kReliable, Durability::kTransientLocal, 4 * kSetpointWindow, 0.0, 0.0};
    case TopicKind::kRequest:
    case TopicKind::kReply:
    case TopicKind::kGoal:
      return {Reliability::kReliable, Durability::kVolatile, 0, 0.0, 0.0};
    case TopicKind::kGoalStatus:
      // Every goal's answer and its changes (a few per goal): a client that subscribes late, or
      // a monitor, still gets the recent ones.
      return {Reliability::kReliable, Durability::kTransientLocal, 256, 0.0, 0.0};
  }
  return {};
}

}  // namespace pkm::runtime
