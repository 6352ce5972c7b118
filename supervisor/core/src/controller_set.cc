#include "pkm/supervisor/controller_set.h"

#include <cmath>
#include <stdexcept>

#include "pkm/supervisor/event_raiser.h"
#include "pkm/supervisor/plant_states.h"
#include "pkm/supervisor/resumption.h"

namespace pkm::supervisor {

ControllerSet::ControllerSet(const SupervisorConfig& config, const PlantStates& states,
                             const Resumption& resumption, EventRaiser& events)
    : states_(&states),
      resumption_(&resumption),
      events_(&events),
      realtime_(config.realtime),
      deadline_cycles_(config.deadline_cycles),
      standby_wait_s_(config.standby_wait_s),
      samples_(config.samples) {
  for (const auto& id : config.controllers) slots_.push_back({id, msg::Effort{}});
  active_ = index(config.active);
  if (active_ < 0) throw std::invalid_argument("active controller '" + config.active + "' unknown");
  // The controller active at the start may be listed: a standby again once another drives (a
  // law swapped in to try, with the known-good law it replaced to fall back on).
  for (const auto& id : config.failover) {
    if (index(id) < 0) throw std::invalid_argument("failover: no controller '" + id + "'");
    failover_.push_back(index(id));
  }
  in_step_.assign(slots_.size(), 1);  // the plant starts once every controller is ready
  record_.robot_id(config.robot_id);
  record_.reason(msg::REASON_NONE);
  record_.controller_id(config.active);
}

int ControllerSet::index(std::string_view id) const noexcept {
  for (std::size_t i = 0; i < slots_.size(); ++i)
    if (slots_[i].id == id) return static_cast<int>(i);
  return -1;
}

bool ControllerSet::keep_newest(int c, const msg::Effort& effort) noexcept {
  msg::Effort& prev = slots_[static_cast<std::size_t>(c)].newest;
  const bool resent = prev.ready() && effort.ready() && effort.seq() == prev.seq() &&
                      effort.segment() == prev.segment();
  if (!prev.ready() || effort.seq() >= prev.seq()) prev = effort;
  if (!realtime_ && !in_step_[c] && c != active_ && states_->have() &&
      effort.seq() >= states_->newest().seq()) {
    in_step_[c] = 1;
    events_->raise(msg::REASON_NONE, msg::STOP_NONE, -1, std::nan(""), std::nan(""),
                   "standby '%s' answers the current state again: in step", id(c).c_str());
  }
  return resent;
}

bool ControllerSet::standby_fresher(long long active_newest) const noexcept {
  for (int c = 0; c < size(); ++c)
    if (c != active_ && newest(c).ready() && as_seq(newest(c).seq()) > active_newest) return true;
  return false;
}

int ControllerSet::healthy_standby(long long fresher_than) const noexcept {
  if (!states_->have()) return -1;
  const std::uint64_t now = states_->newest().seq();
  for (const int c : failover_) {
    if (c == active_) continue;
    const msg::Effort& e = newest(c);
    // Silent (as long as the lost controller, or longer), or warming up: not healthy.
    if (!e.ready() || e.seq() + static_cast<std::uint64_t>(deadline_cycles_) <= now) continue;
    if (as_seq(e.seq()) >= resumption_->resume_at() && e.segment() != resumption_->segment())
      continue;  // an old reference
    if (fresher_than >= 0 && as_seq(e.seq()) <= fresher_than) continue;
    // Lockstep: it answers every state, the one the lost controller did not too.
    if (!realtime_ && (!in_step_[c] || e.seq() < now)) continue;
    bool finite = true;
    for (int i = 0; i < e.actuator_count(); ++i) finite = finite && std::isfinite(e.tau()[i]);
    if (finite) return c;
  }
  return -1;
}

const char* ControllerSet::swap_refusal(int c) const noexcept {
  const msg::Effort& e = newest(c);
  // Only to a controller that answers: it must be running as a shadow, on these states.
  if (!e.ready() || (states_->have() && e.seq() + static_cast<std::uint64_t>(deadline_cycles_) <
                                            states_->newest().seq()))
    return "sends no recent efforts (is it running?)";
  if (as_seq(e.seq()) >= resumption_->resume_at() && e.segment() != resumption_->segment())
    return "answers on a reference a reset replaced";
  if (!realtime_ && !in_step_[c]) return "is out of step with the states (lockstep)";
  return nullptr;
}

bool ControllerSet::standbys_answered(std::int64_t waited_ns) noexcept {
  bool all = true;
  for (int c = 0; c < size(); ++c) {
    if (c == active_ || !in_step_[c]) continue;
    if (newest(c).seq() >= states_->newest().seq()) continue;
    if (static_cast<double>(waited_ns) < standby_wait_s_ * 1e9) {
      all = false;
      continue;
    }
    in_step_[c] = 0;  // a dead or starved standby does not hold the machine
    events_->raise(msg::REASON_DEADLINE_MISSED, msg::STOP_NONE, -1, standby_wait_s_,
                   standby_wait_s_,
                   "standby '%s' did not answer state %lld within %.1f s: out of step, not "
                   "waited for",
                   id(c).c_str(), states_->seq(), standby_wait_s_);
  }
  return all;
}

SupervisorReply ControllerSet::schedule_swap(int c, long long at, std::string_view by) {
  // At a cycle ahead: checked again then (the same checks), repeatable in lockstep.
  if (states_->have() && at <= states_->seq())
    return {false, "cycle " + std::to_string(at) + " has passed (the plant is at cycle " +
                       std::to_string(states_->seq()) + ")"};
  if (at >= samples_)
    return {false, "cycle " + std::to_string(at) + " is past the run's end (" +
                       std::to_string(samples_) + " cycles)"};
  const std::string replaced = swap_at_ >= 0 ? " (replaces the swap to '" + id(swap_to_) +
                                                   "' at cycle " + std::to_string(swap_at_) + ")"
                                             : "";
  swap_to_ = c;
  swap_at_ = at;
  swap_by_ = std::string(by);
  return {true, "swap to '" + id(c) + "' at cycle " + std::to_string(at) + replaced};
}

int ControllerSet::take_due_swap(long long seq) noexcept {
  if (swap_at_ < 0 || seq < swap_at_) return -1;
  const int c = swap_to_;
  swap_at_ = -1;
  swap_to_ = -1;
  return c;
}

const msg::ActiveController& ControllerSet::make_active(int c, long long seq,
                                                        msg::EventReason why) noexcept {
  active_ = c;
  in_step_[static_cast<std::size_t>(c)] = 1;
  record_.seq(static_cast<std::uint64_t>(seq));
  record_.reason(why);
  record_.controller_id(id(c));
  return record_;
}

}  // namespace pkm::supervisor
