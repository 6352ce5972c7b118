#pragma once
// The graph's controllers as the supervisor sees them: which one is active (and the record
// announcing it), each one's newest effort (a swap or a failover starts from it), the failover
// order, which standbys are in step (lockstep: waited for), and a swap scheduled for a cycle
// ahead. It answers who could take over now, and why a swap must be refused; the core makes
// the change. RT: everything but the constructor and schedule_swap().
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <pkm/msg/pkm_msgs.h>

#include "pkm/supervisor/core_types.h"

namespace pkm::supervisor {

class EventRaiser;
class PlantStates;
class Resumption;

class ControllerSet {
 public:
  /// Throws std::invalid_argument naming the field: an unknown active or failover controller.
  ControllerSet(const SupervisorConfig& config, const PlantStates& states,
                const Resumption& resumption, EventRaiser& events);

  /// The index of controller `id`, −1 if the graph has none.
  int index(std::string_view id) const noexcept;
  const std::string& id(int c) const noexcept { return slots_[static_cast<std::size_t>(c)].id; }
  int size() const noexcept { return static_cast<int>(slots_.size()); }
  int active() const noexcept { return active_; }
  const std::string& active_id() const noexcept { return id(active_); }
  /// Who drives since when, and why (the start: the configured one, REASON_NONE).
  const msg::ActiveController& record() const noexcept { return record_; }
  const msg::Effort& newest(int c) const noexcept {
    return slots_[static_cast<std::size_t>(c)].newest;
  }

  /// RT. Keeps controller c's newest effort; a standby out of step (lockstep) that answers the
  /// current state is in step again (an event). True when `effort` is a re-sent answer: the
  /// same state and segment as the one kept.
  bool keep_newest(int c, const msg::Effort& effort) noexcept;
  /// Some controller other than the active one answers a state newer than `active_newest`.
  bool standby_fresher(long long active_newest) const noexcept;
  /// The first healthy standby of the failover order, or −1; with `fresher_than` ≥ 0, only one
  /// whose newest effort answers a newer state than that.
  int healthy_standby(long long fresher_than = -1) const noexcept;
  /// Why controller `c` cannot take over now, or null.
  const char* swap_refusal(int c) const noexcept;
  /// RT, lockstep: every standby in step has answered the current state; one silent for
  /// standby_wait_s (wall time since the state arrived: `waited_ns`) falls out of step (an
  /// event) and is not waited for.
  bool standbys_answered(std::int64_t waited_ns) noexcept;

  /// A swap to `c` at cycle `at` (ahead of the current one, before the run's end) by `by`.
  SupervisorReply schedule_swap(int c, long long at, std::string_view by);
  /// A swap scheduled for a cycle ahead: its cycle (−1: none), and who asked.
  long long scheduled_at() const noexcept { return swap_at_; }
  std::string_view scheduled_by() const noexcept { return swap_by_; }
  /// RT. The scheduled swap's controller once its cycle has come (then unscheduled), else −1.
  int take_due_swap(long long seq) noexcept;

  /// RT. Controller `c` is the active one from cycle `seq` on: the record to announce.
  const msg::ActiveController& make_active(int c, long long seq, msg::EventReason why) noexcept;
  /// RT. Controller `c` (lost) is not waited for until it answers the current state again.
  void set_out_of_step(int c) noexcept { in_step_[static_cast<std::size_t>(c)] = 0; }

 private:
  struct Slot {
    std::string id;
    msg::Effort newest;  // its newest effort (shadows answer every state too): for a swap
  };
  const PlantStates* states_;
  const Resumption* resumption_;
  EventRaiser* events_;
  bool realtime_;
  int deadline_cycles_;
  double standby_wait_s_;
  long long samples_;
  std::vector<Slot> slots_;
  std::vector<int> failover_;  // config.failover as indices, in order
  std::vector<char> in_step_;  // lockstep: per controller, waited for (answers every state)
  int active_ = 0;
  msg::ActiveController record_;
  int swap_to_ = -1;  // a swap scheduled for cycle swap_at_
  long long swap_at_ = -1;
  std::string swap_by_;
};

}  // namespace pkm::supervisor
