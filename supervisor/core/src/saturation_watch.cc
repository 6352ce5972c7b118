#include "pkm/supervisor/saturation_watch.h"

#include <algorithm>
#include <cmath>

#include "pkm/supervisor/event_raiser.h"

namespace pkm::supervisor {

SaturationWatch::SaturationWatch(const SupervisorConfig& config, EventRaiser& events,
                                 SupervisorCounts& counts)
    : events_(&events),
      counts_(&counts),
      dt_(config.dt),
      sustained_s_(config.sustained_saturation_s),
      trip_cycles_(std::max(1L, std::lround(config.sustained_saturation_s / config.dt))),
      summary_(std::max(1L, std::lround(0.1 / config.dt))) {}

const Verdict* SaturationWatch::observe(const CheckResult& r, long long k) noexcept {
  if (r.count == 0) {
    streak_ = 0;
    return nullptr;
  }
  const Verdict& v = r.verdicts[0];
  ++counts_->saturated;
  if (const auto d = summary_.add(v.check, k); d.raise) {
    char text[160];
    format_verdict(text, sizeof text, v);
    events_->raise(event_reason(v.check), msg::STOP_NONE, v.actuator, v.value, v.limit,
                   "%s (saturated; %lld in all)", text, static_cast<long long>(d.total));
  }
  if (++streak_ < trip_cycles_) return nullptr;
  // A controller asking for more than the drives may give is not tracking: the stop its
  // reaction says (default category 1) commands from this cycle on.
  streak_ = 0;
  verdict_ = {Check::kSustainedSaturation,
              v.actuator,
              static_cast<double>(trip_cycles_) * dt_,
              sustained_s_,
              true,
              Input::kEffort};
  return &verdict_;
}

}  // namespace pkm::supervisor
