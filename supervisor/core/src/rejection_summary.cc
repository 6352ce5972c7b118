#include "pkm/supervisor/rejection_summary.h"

#include <stdexcept>

namespace pkm::supervisor {

RejectionSummary::RejectionSummary(std::int64_t window_cycles) : window_cycles_(window_cycles) {
  if (window_cycles < 1)
    throw std::invalid_argument("rejection event window must be at least one cycle");
}

RejectionSummary::Decision RejectionSummary::add(Check check, std::int64_t cycle) noexcept {
  auto& c = per_check_[index(check)];
  ++c.total;
  Decision d;
  d.total = c.total;
  d.unreported = c.total - c.reported;
  // The first of its check, or the first a whole window after that check's last event.
  d.raise = c.total == 1 || cycle - c.last_event_cycle >= window_cycles_;
  if (d.raise) {
    c.reported = c.total;
    c.last_event_cycle = cycle;
  }
  return d;
}

}  // namespace pkm::supervisor
