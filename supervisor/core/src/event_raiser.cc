#include "pkm/supervisor/event_raiser.h"

#include <cstdarg>
#include <cstdio>

#include "pkm/supervisor/plant_states.h"

namespace pkm::supervisor {

void format_verdict(char* buf, std::size_t size, const Verdict& v) noexcept {
  const std::string_view name = to_string(v.check);
  if (v.actuator >= 0)
    std::snprintf(buf, size, "%.*s at %d: value %.6g, limit %.6g", static_cast<int>(name.size()),
                  name.data(), v.actuator, v.value, v.limit);
  else
    std::snprintf(buf, size, "%.*s: value %.6g, limit %.6g", static_cast<int>(name.size()),
                  name.data(), v.value, v.limit);
}

void EventRaiser::raise(msg::EventReason reason, msg::StopCategory stop, int actuator, double value,
                        double limit, const char* format, ...) noexcept {
  event_.reason = reason;
  event_.stop = stop;
  event_.seq = static_cast<std::uint64_t>(states_->seq());
  event_.actuator = actuator;
  event_.value = value;
  event_.limit = limit;
  va_list args;
  va_start(args, format);
  std::vsnprintf(event_.text.data(), event_.text.size(), format, args);
  va_end(args);
  out_->event(event_);
}

}  // namespace pkm::supervisor
