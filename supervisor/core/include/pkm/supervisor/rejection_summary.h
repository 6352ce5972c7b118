#pragma once
// Which of the supervisor's rejections become events. Every rejected effort is recorded on its
// own (the supervisor's `rejections` topic, one sample each: controller, seq claimed, check,
// value, limit); events only summarise them, so that a controller sending bad efforts at 10 kHz
// cannot flood the event log nor hide one rejection behind another: per check, the first
// rejection raises an event, then the first one at least `window_cycles` after that
// check's previous event, carrying how many were rejected since; the rest are counted and
// reported at the end of the run (unreported()).
//
// Run time in the plant's cycles, not wall time (nor seconds, whose sums drift): a lockstep run
// summarises the same way however fast it goes. RT: add() allocates nothing, takes no lock and
// throws nothing.
#include <array>
#include <cstdint>

#include "pkm/supervisor/limits.h"

namespace pkm::supervisor {

class RejectionSummary {
 public:
  /// `window_cycles` ≥ 1: the fewest plant cycles between two events of one check (0.1 s: the
  /// rate / 10). Throws otherwise.
  explicit RejectionSummary(std::int64_t window_cycles);

  struct Decision {
    bool raise = false;           ///< raise an event for this rejection now
    std::int64_t total = 0;       ///< rejections of this check so far, this one included
    std::int64_t unreported = 0;  ///< … of which no event has told yet, this one included
  };

  /// RT. Counts one rejection by `check` at plant cycle `cycle` and says whether to raise its
  /// event (a cycle before the check's last event opens no window).
  /// When it says so, the rejections it counts as unreported are reported by that event.
  Decision add(Check check, std::int64_t cycle) noexcept;

  std::int64_t total(Check check) const noexcept { return per_check_[index(check)].total; }
  /// Rejections of `check` that no event has reported (end of run: one closing event each).
  std::int64_t unreported(Check check) const noexcept {
    const auto& c = per_check_[index(check)];
    return c.total - c.reported;
  }
  /// Marks the unreported rejections of `check` as reported (after the closing event).
  void mark_reported(Check check) noexcept {
    auto& c = per_check_[index(check)];
    c.reported = c.total;
  }
  /// Every check, in enum order (for the closing events).
  static constexpr int kChecks = kCheckCount;
  static Check check_at(int i) noexcept { return static_cast<Check>(i); }

 private:
  struct PerCheck {
    std::int64_t total = 0, reported = 0;
    std::int64_t last_event_cycle = 0;
  };
  static int index(Check c) noexcept {
    const int i = static_cast<int>(c);
    return i >= 0 && i < kChecks ? i : 0;
  }
  std::int64_t window_cycles_;
  std::array<PerCheck, kChecks> per_check_{};
};

}  // namespace pkm::supervisor
