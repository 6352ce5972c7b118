#pragma once
// One record per effort of the active controller that is not applied, so that the recording
// holds every one: rejected by a check (with its value and limit), or not judged bad but not
// forwarded (the supervisor is stopping, a second answer replaced it, the state it answers never
// arrived). RT: fixed-size strings (the check names are NUL-terminated literals), no allocation.
#include <string_view>

#include "pkm/supervisor/core_types.h"

namespace pkm::supervisor {

class PlantStates;

class RejectionRecorder {
 public:
  RejectionRecorder(SupervisorOutputs& out, const PlantStates& states, const SupervisorClock& clock,
                    SupervisorCounts& counts)
      : out_(&out), states_(&states), clock_(&clock), counts_(&counts) {}

  /// RT. A record of `effort` under `check` (`count`: of its kind so far, this one included).
  void record(const msg::Effort& effort, std::string_view check, msg::EventReason reason,
              int actuator, double value, double limit, long long count) noexcept;
  /// RT. Not applied, not judged bad: on record as `why` (no event: the events tell the stop;
  /// the others are transport artefacts), counted in `count` and in counts().unforwarded.
  void not_forwarded(const msg::Effort& effort, std::string_view why, long long& count) noexcept;

 private:
  SupervisorOutputs* out_;
  const PlantStates* states_;
  const SupervisorClock* clock_;
  SupervisorCounts* counts_;
  msg::Rejection rejection_;
};

}  // namespace pkm::supervisor
