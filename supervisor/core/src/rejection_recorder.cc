#include "pkm/supervisor/rejection_recorder.h"

#include <cmath>

#include "pkm/supervisor/plant_states.h"

namespace pkm::supervisor {

void RejectionRecorder::record(const msg::Effort& e, std::string_view check,
                               msg::EventReason reason, int actuator, double value, double limit,
                               long long count) noexcept {
  rejection_.seq(e.seq());
  rejection_.state_seq(states_->have() ? states_->newest().seq() : 0);
  rejection_.stamp_ns(clock_->now_ns);
  rejection_.effort_stamp_ns(e.stamp_ns());
  rejection_.value(value);
  rejection_.limit(limit);
  rejection_.count(static_cast<std::uint64_t>(count));
  rejection_.reason(reason);
  rejection_.actuator(static_cast<std::int16_t>(actuator));
  rejection_.controller_id(e.controller_id());
  rejection_.check(check.data());  // the names are NUL-terminated literals
  out_->rejection(rejection_);
}

void RejectionRecorder::not_forwarded(const msg::Effort& e, std::string_view why,
                                      long long& count) noexcept {
  ++counts_->unforwarded;
  record(e, why, msg::REASON_NONE, -1, static_cast<double>(e.seq()), std::nan(""), ++count);
}

}  // namespace pkm::supervisor
