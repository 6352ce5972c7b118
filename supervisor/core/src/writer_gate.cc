#include "pkm/supervisor/writer_gate.h"

#include <cmath>

#include "pkm/supervisor/controller_set.h"
#include "pkm/supervisor/event_raiser.h"
#include "pkm/supervisor/plant_states.h"
#include "pkm/supervisor/rejection_recorder.h"

namespace pkm::supervisor {

WriterGate::WriterGate(const SupervisorConfig& config, const ControllerSet& controllers,
                       const PlantStates& states, EventRaiser& events, RejectionRecorder& records,
                       SupervisorCounts& counts)
    : config_(&config),
      controllers_(&controllers),
      states_(&states),
      events_(&events),
      records_(&records),
      counts_(&counts),
      binding_(static_cast<int>(config.controllers.size())),
      event_window_cycles_(std::lround(0.1 / config.dt)) {}

WriterGate::Admission WriterGate::admit(const msg::Effort& effort, int c, std::uint64_t writer,
                                        std::uint64_t writer_key) noexcept {
  if (writer == 0 || c < 0) return Admission::kAdmitted;
  const auto& keys = config_->controller_keys;
  if (c < static_cast<int>(keys.size()) && keys[c] != 0 && writer_key != keys[c]) {
    refuse_foreign(effort, "foreign_identity", "identity", writer_key, keys[c]);
    return Admission::kRefused;
  }
  if (binding_.on_effort(c, writer) == WriterBinding::Verdict::kBound) return Admission::kAdmitted;
  if (binding_.conflict().controller == c)
    return refuse_start(effort, c) ? Admission::kConflictAtStart : Admission::kRefused;
  refuse_foreign(effort, "foreign_writer", "writer", writer, binding_.writer_of(c));
  return Admission::kRefused;
}

// An effort under controller c's id that is not its own: refused, on record as `check`, an event
// at most every 100 ms. `what` names the source (a writer, an identity): `got`, not `own`.
void WriterGate::refuse_foreign(const msg::Effort& e, const char* check, const char* what,
                                std::uint64_t got, std::uint64_t own) noexcept {
  ++counts_->foreign;
  records_->record(e, check, msg::REASON_FOREIGN_WRITER, -1, std::nan(""), std::nan(""),
                   counts_->foreign);
  const long long seq = states_->seq();
  if (foreign_event_at_ >= 0 && seq - foreign_event_at_ < event_window_cycles_) return;
  foreign_event_at_ = seq;
  events_->raise(msg::REASON_FOREIGN_WRITER, msg::STOP_NONE, -1, std::nan(""), std::nan(""),
                 "an effort under '%s' from %s %llx, not its own (%llx): refused (%lld in all)",
                 e.controller_id().c_str(), what, static_cast<unsigned long long>(got),
                 static_cast<unsigned long long>(own), counts_->foreign);
}

// The gate's conflict: on record; the first time an event, and true (the cell does not start).
bool WriterGate::refuse_start(const msg::Effort& e, int c) noexcept {
  ++counts_->foreign;
  records_->record(e, kWriterConflict.data(), msg::REASON_FOREIGN_WRITER, -1, std::nan(""),
                   std::nan(""), counts_->foreign);
  if (start_refused_) return false;
  start_refused_ = true;
  const auto& k = binding_.conflict();
  events_->raise(msg::REASON_FOREIGN_WRITER, msg::STOP_CAT0, -1, std::nan(""), std::nan(""),
                 "two writers under '%s' at the start (%016llx, %016llx): the cell does not start",
                 controllers_->id(c).c_str(), static_cast<unsigned long long>(k.first),
                 static_cast<unsigned long long>(k.second));
  return true;
}

// Bounded: a writer that never speaks does not hold the cell for more than kWriterGateS. Only
// where writers are known (the node passes them).
bool WriterGate::holds_start(int effort_writers, std::int64_t now_ns) const noexcept {
  constexpr double kWriterGateS = 2.0;
  if (binding_.started() || states_->newest().seq() != 0 || binding_.writers_seen() == 0)
    return false;
  const double waited_s = static_cast<double>(now_ns - states_->first_ns()) * 1e-9;
  return binding_.writers_seen() < effort_writers && waited_s < kWriterGateS;
}

}  // namespace pkm::supervisor
