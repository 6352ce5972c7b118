#pragma once
// Which of the active controller's efforts may become a command, and why not. Each effort is
// filed: rejected (from the future, a late one beyond its bound, a second answer to a state
// already answered: the core judges and records the verdict), on record only (on a reference a
// resume replaced, not ready, repeated, answering a state the stop commanded), kept for this
// state's command (pending), for a state not yet received (early), or — realtime — forwarded late
// for its own state within late_effort_cycles, newer than every command sent. Commands leave in
// increasing seq. RT: no allocation, no throw.
#include <optional>

#include <pkm/msg/pkm_msgs.h>

#include "pkm/supervisor/core_types.h"
#include "pkm/supervisor/limits.h"
#include "pkm/types.h"

namespace pkm::supervisor {

class DriveCommands;
class PlantStates;
class RejectionRecorder;
class Resumption;
class StopMachine;

class EffortArbiter {
 public:
  struct Parts {
    const PlantStates& states;
    const DriveCommands& commands;
    const Resumption& resumption;
    const StopMachine& stops;
    LimitChecker& checker;
    RejectionRecorder& records;
    SupervisorCounts& counts;
  };
  EffortArbiter(const SupervisorConfig& config, int actuators, Parts parts);

  /// An effort of the active controller for state `claimed` (`newest`: the newest state's seq,
  /// −1 before any; `future`: beyond reach; `on_reference`: on the reference in force; `resent`:
  /// the same answer again). The verdict to reject it with, or null: filed.
  const Verdict* file(const msg::Effort& effort, long long claimed, long long newest, bool future,
                      bool on_reference, bool resent) noexcept;
  /// RT. A new state: an effort not commanded yet is forwarded late (realtime, within its bound)
  /// or superseded; an early one for this state becomes pending.
  void on_new_state() noexcept;
  /// RT. A new active controller whose newest effort is `newest`: the old one's answers are not
  /// its own; its answer to the current state (or a later one) is kept.
  void hand_to(const msg::Effort& newest) noexcept;

  bool has_pending() const noexcept { return pending_.has_value(); }
  const msg::Effort& pending() const noexcept { return *pending_; }
  /// RT. The pending effort, no longer pending.
  msg::Effort take_pending() noexcept;
  /// RT. The pending effort (if any) is not forwarded: the stop commands, in mode `mode`.
  void drop_pending(Mode mode) noexcept;
  /// An effort this many cycles older than the newest state may still be forwarded (realtime).
  long long late_allowance() const noexcept { return realtime_ ? late_effort_cycles_ : 0; }

 private:
  /// Realtime, running, within late_effort_cycles, newer than every command sent.
  bool late_but_usable(long long claimed) const noexcept;
  /// Becomes the pending effort, the one it replaces on record as superseded.
  void make_pending(const msg::Effort& effort) noexcept;
  /// Neither late-usable nor current: the checker classifies it (recorded, never applied).
  const Verdict* classify_late(const msg::Effort& effort, long long claimed,
                               long long newest) noexcept;

  Parts parts_;
  bool realtime_;
  long long late_effort_cycles_;
  int n_;
  std::optional<msg::Effort> pending_;  // the effort to command next (this state's, or late)
  std::optional<msg::Effort> early_;    // … or for a state not yet received
  Verdict verdict_;
  JointVector tau_, scratch_;
};

}  // namespace pkm::supervisor
