#pragma once
// The active controller's watchdog. Realtime decides in the plant's cycles (a stall of the whole
// host, the plant's clock included, is no controller loss): silent for deadline_cycles states,
// or none of its efforts forwarded for as long (it answers, but too late, or only with efforts
// that are rejected) → lost; a standby that answers newer states takes over after
// failover_after_cycles already. Lockstep has no clock: a DDS deadline or liveliness loss
// confirmed by as long a silence in wall time. It runs once the active controller has answered
// in the clocked run (a swap: once the new one has). RT: no allocation, no throw.
#include <array>
#include <cstdint>

#include "pkm/supervisor/core_types.h"
#include "pkm/supervisor/silence_histogram.h"

namespace pkm::supervisor {

class ControllerSet;

class ControllerWatchdog {
 public:
  explicit ControllerWatchdog(const SupervisorConfig& config);

  /// An answer of the active controller (ready, on the reference in force, not from the future)
  /// for state `claimed`, at `now_ns`.
  void on_answer(long long claimed, std::int64_t now_ns) noexcept;
  /// One of its efforts was forwarded (at the newest state `seq`), or it may drive again from
  /// `seq` on (running again after a reset): the "nothing forwarded" count starts there.
  void on_forwarded(long long seq) noexcept { last_forward_at_ = seq; }
  /// A new active controller (its newest effort answers `newest_seq`) from state `seq` on; the
  /// old one's DDS flags are not its own.
  void restart(long long newest_seq, long long seq, std::int64_t now_ns) noexcept;
  /// DEADLINE misses or liveliness losses since the last step.
  void flag(const SupervisorLink& link) noexcept;
  bool armed() const noexcept { return seen_; }
  /// The newest seq the active controller answered.
  long long last_answer() const noexcept { return last_answer_seq_; }

  struct Finding {
    enum class Kind { kNone, kFailOver, kLost } kind = Kind::kNone;
    int standby = -1;  ///< kFailOver: the standby that takes over
    std::array<char, 160> why{};
  };
  /// RT. This step's finding at state `seq` (running, armed, a state there).
  const Finding& judge(const SupervisorLink& link, const ControllerSet& controllers, long long seq,
                       std::int64_t now_ns) noexcept;

  /// Realtime: the active controller's silences while a standby answered (the first second of
  /// the clocked run apart), what the failover default is chosen from.
  const SilenceHistogram& silences() const noexcept { return silences_; }
  void close() noexcept { silences_.close(); }

 private:
  const Finding& realtime(const SupervisorLink& link, const ControllerSet& controllers,
                          long long seq) noexcept;
  const Finding& found(Finding::Kind kind, int standby, const char* format, ...) noexcept
      __attribute__((format(printf, 4, 5)));

  bool realtime_;
  int deadline_cycles_, failover_after_cycles_;
  double dt_;
  std::int64_t last_answer_ns_ = 0;
  long long last_answer_seq_ = -1;
  long long last_forward_at_ = -1;  // the newest state's seq when its effort was last forwarded
  bool seen_ = false;
  bool dds_flagged_ = false;  // DEADLINE missed or LIVELINESS lost since its last effort
  SilenceHistogram silences_;
  Finding finding_;
};

}  // namespace pkm::supervisor
