#include "pkm/supervisor/core_types.h"

namespace pkm::supervisor {

const char* to_string(Mode m) noexcept {
  switch (m) {
    case Mode::kReady:
      return "ready";
    case Mode::kRunning:
      return "running";
    case Mode::kStopping:
      return "stopping";
    case Mode::kHolding:
      return "holding";
    case Mode::kStopped:
      return "stopped";
  }
  return "?";
}

msg::EventReason event_reason(Check check) noexcept {
  switch (check) {
    case Check::kWrongSize:
    case Check::kWrongRobot:
      return msg::REASON_WRONG_ROBOT;
    case Check::kNonFinite:
      return msg::REASON_NON_FINITE;
    case Check::kStaleSeq:
      return msg::REASON_STALE_SEQ;
    case Check::kOutOfOrderSeq:
    case Check::kFutureSeq:
      return msg::REASON_OUT_OF_ORDER_SEQ;
    case Check::kEffortLimit:
    case Check::kSustainedSaturation:
      return msg::REASON_EFFORT_LIMIT;
    case Check::kEffortRate:
      return msg::REASON_EFFORT_RATE_LIMIT;
    case Check::kJointPosition:
    case Check::kJointVelocity:
      return msg::REASON_JOINT_LIMIT;
    case Check::kWorkspace:
      return msg::REASON_WORKSPACE_LIMIT;
    case Check::kInternalForce:
    case Check::kInternalForceComponent:
      return msg::REASON_INTERNAL_FORCE;
    default:
      return msg::REASON_INTERNAL_ERROR;
  }
}

Reactions::Reactions() {
  constexpr msg::StopCategory kStops[] = {msg::STOP_CAT0, msg::STOP_CAT1, msg::STOP_CAT2};
  for (int c = 0; c < kCheckCount; ++c) {
    const int stop = check_info(static_cast<Check>(c)).default_stop;
    by_check[c] = stop >= 0 && stop <= 2 ? kStops[stop] : msg::STOP_NONE;
  }
}

}  // namespace pkm::supervisor
