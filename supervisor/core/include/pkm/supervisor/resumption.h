#pragma once
// A reset's way back to running: refused while its cause persists (the caller's checks); accepted,
// it may first wait for the drives' latched fault to clear (CiA 402 fault reset), then re-times
// the reference (msg::Resume): the motion paused where the stop began and re-enters from the
// measured pose, from cycle R = the reset's + resume_lead_s on. Until R the stop's command stays;
// from R the controller drives again, and only efforts computed on the new reference (segment)
// count. A stop or a trip calls a reset off. RT: everything but the operator's accept calls.
#include <cstdint>
#include <string>
#include <string_view>

#include "pkm/supervisor/core_types.h"

namespace pkm::supervisor {

class EventRaiser;

class Resumption {
 public:
  Resumption(const SupervisorConfig& config, SupervisorOutputs& out, EventRaiser& events);

  /// The operator `by` asked for a reset; true: the drives' fault is reset first (torque-off
  /// commands carry the request until a state says it is gone). May allocate.
  void accept(std::string_view by, bool drives_faulted);
  /// RT. The reference re-timed from `state`'s pose at cycle `seq` (paused at `paused_at`, −1:
  /// not paused): the resume is published and an event says so.
  void begin(long long seq, long long paused_at, const msg::JointState& state) noexcept;
  /// RT. The resume cycle has come.
  bool due(long long seq) const noexcept { return resuming_ && seq >= resume_at_; }
  /// RT. … and is done: an event says who reset, and the controller drives again.
  void complete() noexcept;
  /// RT. A stop or a trip calls it off (a resume already announced stays announced: its
  /// reference is never driven).
  void cancel() noexcept;

  bool resetting() const noexcept { return resetting_; }
  bool resuming() const noexcept { return resuming_; }
  /// The reference segment in force (0: the run's own; n after the n-th resume), and the cycle
  /// from which only its efforts count.
  std::uint32_t segment() const noexcept { return segment_; }
  long long resume_at() const noexcept { return resume_at_; }

 private:
  SupervisorOutputs* out_;
  EventRaiser* events_;
  std::uint64_t robot_id_;
  long long lead_cycles_, reentry_cycles_;
  std::string by_;           // who asked for the reset under way
  bool resetting_ = false;   // waiting for the drives' fault reset
  bool resuming_ = false;    // waiting for the resume cycle
  long long resume_at_ = 0;  // from this cycle on, efforts of segment_ only
  std::uint32_t segment_ = 0;
  msg::Resume resume_;
};

}  // namespace pkm::supervisor
