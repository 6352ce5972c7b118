#pragma once
// The plant loop's pace. Realtime: an absolute-time periodic loop, cycle k starting at
// start + k·dt, so lateness does not accumulate; lockstep: no pace (the graph's answers are the
// clock), or at most lockstep_max_rate_hz. Pure but for the clock, which is injected so the slip
// rule is tested with a fake one.
#include <chrono>

namespace pkm::plant_server {

/// The time the loop runs on.
class LoopClock {
 public:
  using time_point = std::chrono::steady_clock::time_point;
  virtual ~LoopClock() = default;
  virtual time_point now() noexcept = 0;
  virtual void sleep_until(time_point t) noexcept = 0;
};

/// The process's monotonic clock (std::chrono::steady_clock, std::this_thread::sleep_until).
LoopClock& steady_loop_clock() noexcept;

class LoopPacing {
 public:
  using time_point = LoopClock::time_point;
  using nanoseconds = std::chrono::nanoseconds;

  /// `dt`: the control period (s); `lockstep_max_rate_hz` ≤ 0: lockstep unpaced. The run's
  /// clock starts now.
  LoopPacing(bool realtime, double dt, double lockstep_max_rate_hz, LoopClock& clock) noexcept;

  /// How cycle k started.
  struct CycleStart {
    bool slipped = false;        ///< the clock slipped at this cycle
    nanoseconds late{0};         ///< … by this much
    bool worth_logging = false;  ///< the first 20 slips and every 100th: a log line each
  };
  /// RT. Waits for cycle k's start (paced cycles after the first). Realtime, more than a period
  /// late (the plant itself was not scheduled): the clock slips instead of racing through the
  /// cycles it missed, each with no time left for its command — that would turn one stall of
  /// the host into a streak of missed commands and a lost controller. The cycle starts now and
  /// every later one as late. Simulated time is unaffected; a drive bridge could not do this.
  CycleStart begin_cycle(long long k) noexcept;
  /// RT. Cycle 0's command has arrived: cycle 1 starts one pace from now (the clock starts with
  /// every node answering, not with a controller still loading its setpoints).
  void first_cycle_answered() noexcept;

  time_point cycle_start() const noexcept { return cycle_start_; }
  /// Realtime: when this cycle's command must have arrived (90 % of the period on).
  time_point command_deadline() const noexcept { return cycle_start_ + budget_; }
  bool paced() const noexcept { return pace_s_ > 0; }
  long long clock_slips() const noexcept { return clock_slips_; }
  nanoseconds slipped() const noexcept { return slipped_; }

 private:
  LoopClock& clock_;
  bool realtime_;
  double pace_s_;  // realtime: dt; lockstep: 1 / cap, or 0
  nanoseconds period_, budget_;
  time_point run_start_, cycle_start_;
  long long clock_slips_ = 0;  // cycles started more than a period late
  nanoseconds slipped_{0};     // … and by how much, in all
};

}  // namespace pkm::plant_server
