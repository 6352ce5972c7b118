#include "pkm/supervisor/effort_arbiter.h"

#include <algorithm>
#include <cmath>

#include "pkm/supervisor/drive_commands.h"
#include "pkm/supervisor/plant_states.h"
#include "pkm/supervisor/rejection_recorder.h"
#include "pkm/supervisor/resumption.h"
#include "pkm/supervisor/stop_machine.h"

namespace pkm::supervisor {

EffortArbiter::EffortArbiter(const SupervisorConfig& config, int actuators, Parts parts)
    : parts_(parts),
      realtime_(config.realtime),
      late_effort_cycles_(config.late_effort_cycles),
      n_(actuators),
      tau_(actuators),
      scratch_(actuators) {}

bool EffortArbiter::late_but_usable(long long claimed) const noexcept {
  const auto& states = parts_.states;
  const long long newest = as_seq(states.newest().seq());
  return realtime_ && parts_.stops.mode() == Mode::kRunning && states.have() &&
         claimed > parts_.commands.answered() && claimed < newest &&
         newest - claimed <= late_effort_cycles_ && claimed >= parts_.resumption.resume_at() &&
         states.recent(claimed) != nullptr;
}

void EffortArbiter::make_pending(const msg::Effort& effort) noexcept {
  if (pending_) parts_.records.not_forwarded(*pending_, "superseded", parts_.counts.superseded);
  pending_ = effort;
}

const Verdict* EffortArbiter::file(const msg::Effort& effort, long long claimed, long long newest,
                                   bool future, bool on_reference, bool resent) noexcept {
  auto& counts = parts_.counts;
  auto& records = parts_.records;
  const long long answered = parts_.commands.answered();
  const bool have = parts_.states.have();
  const Mode mode = parts_.stops.mode();
  if (future) {
    verdict_ = {Check::kFutureSeq,
                -1,
                static_cast<double>(claimed),
                static_cast<double>(newest + PlantStates::kMaxLead),
                true,
                Input::kSeq};
    return &verdict_;
  }
  if (!on_reference) {
    records.record(effort, "old_reference", msg::REASON_NONE, -1,
                   static_cast<double>(effort.segment()),
                   static_cast<double>(parts_.resumption.segment()), ++counts.old_reference);
  } else if (!effort.ready()) {  // warming up (no setpoint yet): never forwarded, on record
    records.record(effort, "not_ready", msg::REASON_NONE, -1, static_cast<double>(claimed),
                   std::nan(""), ++counts.not_ready);
  } else if (claimed <= answered && resent) {
    // Nothing wrong: that state has its command. On record, no event.
    records.record(effort, "repeated_seq", msg::REASON_STALE_SEQ, -1, static_cast<double>(claimed),
                   static_cast<double>(answered + 1), ++counts.repeats);
  } else if (have && claimed == newest && claimed != answered) {
    make_pending(effort);
  } else if (!have || claimed > newest) {
    if (early_) records.not_forwarded(*early_, "superseded", counts.superseded);
    early_ = effort;  // the controller was faster than our copy of the state
  } else if (claimed <= answered && claimed < parts_.resumption.resume_at()) {
    // Answered during the stop a reset ended: the stop commanded that state.
    records.not_forwarded(effort, to_string(Mode::kStopped),
                          counts.while_stopped[static_cast<int>(Mode::kStopped)]);
  } else if (claimed <= answered && mode != Mode::kRunning) {
    // Stopping, holding or stopped: the stop answered that state without the controller.
    records.not_forwarded(effort, to_string(mode), counts.while_stopped[static_cast<int>(mode)]);
  } else if (claimed == answered) {
    // A second, different answer to the state just answered: too late to apply.
    verdict_ = {
        Check::kStaleSeq, -1, static_cast<double>(claimed), static_cast<double>(answered + 1), true,
        Input::kSeq};
    return &verdict_;
  } else if (late_but_usable(claimed)) {
    // Realtime, late but within its bound: the next command, for its own state — unless a newer
    // one waits already.
    if (pending_ && as_seq(pending_->seq()) > claimed)
      records.not_forwarded(effort, "superseded", counts.superseded);
    else
      make_pending(effort);
  } else {
    return classify_late(effort, claimed, newest);
  }
  return nullptr;
}

const Verdict* EffortArbiter::classify_late(const msg::Effort& effort, long long claimed,
                                            long long newest) noexcept {
  for (int i = 0; i < n_; ++i) tau_[i] = effort.tau()[i];
  const auto& r = parts_.checker.check_effort(effort.seq(), tau_, scratch_);
  // Judged, not applied: the rate baseline stays what the drives apply.
  (void)parts_.checker.set_last_output(parts_.commands.applied());
  if (r.tripped) {
    verdict_ = r.trip_verdict();
    return &verdict_;
  }
  // Newer than the checker's last state (states not stepped yet), older than ours.
  verdict_ = {
      Check::kStaleSeq,
      -1,
      static_cast<double>(claimed),
      static_cast<double>(std::max(parts_.commands.answered() + 1, newest - late_allowance())),
      true,
      Input::kSeq};
  return &verdict_;
}

void EffortArbiter::on_new_state() noexcept {
  auto& counts = parts_.counts;
  auto& records = parts_.records;
  const std::uint64_t seq = parts_.states.newest().seq();
  // An effort not commanded yet: realtime still forwards it, late, within its bound; else it
  // was never commanded.
  if (pending_ && !late_but_usable(as_seq(pending_->seq()))) {
    records.not_forwarded(*pending_, "superseded", counts.superseded);
    pending_.reset();
  }
  if (early_ && early_->seq() == seq) make_pending(*early_);
  if (early_ && early_->seq() < seq)
    records.not_forwarded(*early_, "state_not_seen", counts.state_not_seen);
  if (early_ && early_->seq() <= seq) early_.reset();
}

void EffortArbiter::hand_to(const msg::Effort& newest) noexcept {
  pending_.reset();
  early_.reset();
  const auto& states = parts_.states;
  if (!states.have()) return;
  const std::uint64_t seq = states.newest().seq();
  if (newest.seq() == seq && parts_.commands.answered() != as_seq(seq))
    pending_ = newest;
  else if (newest.seq() > seq)
    early_ = newest;
}

msg::Effort EffortArbiter::take_pending() noexcept {
  const msg::Effort e = *pending_;
  pending_.reset();
  return e;
}

void EffortArbiter::drop_pending(Mode mode) noexcept {
  if (pending_)  // the stop commands, not the controller
    parts_.records.not_forwarded(*pending_, to_string(mode),
                                 parts_.counts.while_stopped[static_cast<int>(mode)]);
  pending_.reset();
}

}  // namespace pkm::supervisor
