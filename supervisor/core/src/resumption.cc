#include "pkm/supervisor/resumption.h"

#include <algorithm>
#include <cmath>

#include "pkm/supervisor/event_raiser.h"

namespace pkm::supervisor {

Resumption::Resumption(const SupervisorConfig& config, SupervisorOutputs& out, EventRaiser& events)
    : out_(&out),
      events_(&events),
      robot_id_(config.robot_id),
      lead_cycles_(std::max(1L, std::lround(config.resume_lead_s / config.dt))),
      reentry_cycles_(std::max(1L, std::lround(config.reentry_s / config.dt))) {}

void Resumption::accept(std::string_view by, bool drives_faulted) {
  by_ = std::string(by);
  resetting_ = drives_faulted;
}

void Resumption::begin(long long seq, long long paused_at, const msg::JointState& state) noexcept {
  resetting_ = false;
  resuming_ = true;
  ++segment_;
  resume_at_ = seq + lead_cycles_;
  const long long pause = paused_at >= 0 ? std::min(paused_at, seq) : seq;
  resume_.robot_id(robot_id_);
  resume_.segment(segment_);
  resume_.pause_seq(static_cast<std::uint64_t>(pause));
  resume_.resume_seq(static_cast<std::uint64_t>(resume_at_));
  resume_.reentry_cycles(static_cast<std::uint64_t>(reentry_cycles_));
  resume_.pose_count(state.pose_count());
  resume_.x_from(state.x());
  out_->resume(resume_);
  events_->raise(msg::REASON_RESET, msg::STOP_NONE, -1, std::nan(""), std::nan(""),
                 "reset by %.*s: the reference re-enters from the held pose at cycle %lld "
                 "(paused at %lld, segment %u)",
                 static_cast<int>(by_.size()), by_.data(), resume_at_, pause,
                 static_cast<unsigned>(segment_));
}

void Resumption::complete() noexcept {
  resuming_ = false;
  events_->raise(msg::REASON_RESUMED, msg::STOP_NONE, -1, std::nan(""), std::nan(""),
                 "reset by %.*s: running (segment %u)", static_cast<int>(by_.size()), by_.data(),
                 static_cast<unsigned>(segment_));
  by_.clear();  // keeps its capacity: no allocation
}

void Resumption::cancel() noexcept {
  resetting_ = false;
  resuming_ = false;
  by_.clear();
}

}  // namespace pkm::supervisor
