#include "pkm/supervisor/controller_watchdog.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>

#include "pkm/supervisor/controller_set.h"

namespace pkm::supervisor {

ControllerWatchdog::ControllerWatchdog(const SupervisorConfig& config)
    : realtime_(config.realtime),
      deadline_cycles_(config.deadline_cycles),
      failover_after_cycles_(config.failover_after_cycles),
      dt_(config.dt),
      silences_(std::max(1L, std::lround(1.0 / config.dt))) {}

void ControllerWatchdog::on_answer(long long claimed, std::int64_t now_ns) noexcept {
  // The watchdog counts answers: a controller that only says "not ready" (its kinematics
  // failed, …) is as lost as a silent one.
  last_answer_ns_ = now_ns;
  last_answer_seq_ = std::max(last_answer_seq_, claimed);
  dds_flagged_ = false;
  // Cycle 0 is the plant's start handshake (it waits for command 0, then starts its clock):
  // the watchdog runs from the first effort of the clocked run.
  if (claimed >= 1) seen_ = true;
}

void ControllerWatchdog::restart(long long newest_seq, long long seq,
                                 std::int64_t now_ns) noexcept {
  last_answer_seq_ = newest_seq;
  last_forward_at_ = std::max(last_forward_at_, seq);
  last_answer_ns_ = now_ns;
  seen_ = true;
  dds_flagged_ = false;
}

void ControllerWatchdog::flag(const SupervisorLink& link) noexcept {
  dds_flagged_ = dds_flagged_ || link.deadline_missed > 0 || link.liveliness_lost > 0;
}

const ControllerWatchdog::Finding& ControllerWatchdog::found(Finding::Kind kind, int standby,
                                                             const char* format, ...) noexcept {
  finding_.kind = kind;
  finding_.standby = standby;
  va_list args;
  va_start(args, format);
  std::vsnprintf(finding_.why.data(), finding_.why.size(), format, args);
  va_end(args);
  return finding_;
}

const ControllerWatchdog::Finding& ControllerWatchdog::judge(const SupervisorLink& link,
                                                             const ControllerSet& controllers,
                                                             long long seq,
                                                             std::int64_t now_ns) noexcept {
  if (realtime_) return realtime(link, controllers, seq);
  if (dds_flagged_ && static_cast<double>(now_ns - last_answer_ns_) >= deadline_cycles_ * dt_ * 1e9)
    return found(Finding::Kind::kLost, -1,
                 "liveliness lost, no effort for %d periods (deadline %d)", deadline_cycles_,
                 deadline_cycles_);
  finding_.kind = Finding::Kind::kNone;
  return finding_;
}

// In the plant's cycles: a standby that answers takes over after failover_after_cycles
// unanswered states; silent for deadline_cycles, or none of its efforts forwarded for as long,
// the controller is lost.
const ControllerWatchdog::Finding& ControllerWatchdog::realtime(const SupervisorLink& link,
                                                                const ControllerSet& controllers,
                                                                long long seq) noexcept {
  const long long silent = seq - last_answer_seq_;
  if (controllers.size() > 1)
    silences_.observe(seq, silent, controllers.standby_fresher(last_answer_seq_));
  if (silent >= failover_after_cycles_ && silent < deadline_cycles_)
    if (const int standby = controllers.healthy_standby(last_answer_seq_); standby >= 0)
      return found(Finding::Kind::kFailOver, standby,
                   "no effort for %lld cycles, a standby answers", silent);
  if (silent >= deadline_cycles_)
    return found(Finding::Kind::kLost, -1,
                 link.liveliness_lost > 0
                     ? "liveliness lost, no effort for %lld cycles (deadline %lld)"
                 : dds_flagged_ ? "deadline missed, no effort for %lld cycles (deadline %lld)"
                                : "no effort for %lld cycles (deadline %lld)",
                 silent, static_cast<long long>(deadline_cycles_));
  if (const long long unusable = seq - last_forward_at_; unusable >= deadline_cycles_)
    return found(Finding::Kind::kLost, -1,
                 "none of its efforts forwarded for %lld cycles (its newest answers a state %lld "
                 "cycles old)",
                 unusable, silent);
  finding_.kind = Finding::Kind::kNone;
  return finding_;
}

}  // namespace pkm::supervisor
