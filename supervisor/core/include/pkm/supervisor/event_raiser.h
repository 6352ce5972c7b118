#pragma once
// The supervisor's events, formatted into one fixed buffer and handed to the outputs: each
// carries the current state's seq. RT: raise() allocates nothing and throws nothing.
#include <cstddef>

#include "pkm/supervisor/core_types.h"
#include "pkm/supervisor/limits.h"

namespace pkm::supervisor {

class PlantStates;

/// "effort_limit at 2: value 31.2, limit 20" into `buf` (no allocation).
void format_verdict(char* buf, std::size_t size, const Verdict& verdict) noexcept;

class EventRaiser {
 public:
  EventRaiser(SupervisorOutputs& out, const PlantStates& states) : out_(&out), states_(&states) {}
  /// RT. One event (printf-style text) at the current state.
  void raise(msg::EventReason reason, msg::StopCategory stop, int actuator, double value,
             double limit, const char* format, ...) noexcept __attribute__((format(printf, 7, 8)));

 private:
  SupervisorOutputs* out_;
  const PlantStates* states_;
  SupervisorEvent event_;
};

}  // namespace pkm::supervisor
