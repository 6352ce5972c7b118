#pragma once
// Efforts the checks saturated (clamped to a limit instead of tripping): each forwarded one is
// counted, an event at most every 100 ms of run time tells how many; saturated on every cycle for
// sustained_saturation_s, the controller is not tracking — it asks for more than the drives may
// give — and that is a trip (kSustainedSaturation). RT: no allocation, no throw.
#include "pkm/supervisor/core_types.h"
#include "pkm/supervisor/limits.h"
#include "pkm/supervisor/rejection_summary.h"

namespace pkm::supervisor {

class EventRaiser;

class SaturationWatch {
 public:
  SaturationWatch(const SupervisorConfig& config, EventRaiser& events, SupervisorCounts& counts);
  /// RT. The checks `r` of the effort forwarded for state `k`: the sustained-saturation verdict
  /// to trip with, or null.
  const Verdict* observe(const CheckResult& r, long long k) noexcept;
  /// RT. The streak is broken (a rejection, a new controller, a resume).
  void reset() noexcept { streak_ = 0; }

 private:
  EventRaiser* events_;
  SupervisorCounts* counts_;
  double dt_, sustained_s_;
  long long trip_cycles_;
  long long streak_ = 0;
  RejectionSummary summary_;
  Verdict verdict_;
};

}  // namespace pkm::supervisor
