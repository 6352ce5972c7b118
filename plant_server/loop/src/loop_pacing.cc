#include "pkm/plant_server/loop_pacing.h"

#include <thread>

namespace pkm::plant_server {

namespace {

class SteadyLoopClock final : public LoopClock {
 public:
  time_point now() noexcept override { return std::chrono::steady_clock::now(); }
  void sleep_until(time_point t) noexcept override { std::this_thread::sleep_until(t); }
};

}  // namespace

LoopClock& steady_loop_clock() noexcept {
  static SteadyLoopClock clock;
  return clock;
}

LoopPacing::LoopPacing(bool realtime, double dt, double lockstep_max_rate_hz,
                       LoopClock& clock) noexcept
    : clock_(clock),
      realtime_(realtime),
      pace_s_(realtime ? dt : (lockstep_max_rate_hz > 0 ? 1.0 / lockstep_max_rate_hz : 0.0)),
      period_(static_cast<long long>(dt * 1e9)),
      budget_(static_cast<long long>(0.9 * dt * 1e9)),
      run_start_(clock.now()),
      cycle_start_(run_start_) {}

LoopPacing::CycleStart LoopPacing::begin_cycle(long long k) noexcept {
  CycleStart s;
  if (pace_s_ <= 0 || k <= 0) return s;
  cycle_start_ = run_start_ + nanoseconds(static_cast<long long>(k * pace_s_ * 1e9));
  const auto now = clock_.now();
  // Lockstep has no clock to keep: a late cycle (the graph waited, e.g. for a failover) moves
  // the grid, so the cycles after it still run no faster than the cap — catching up would race
  // through them, faster than an operator or a test acting in wall time expects.
  if (!realtime_ && now > cycle_start_) {
    run_start_ += now - cycle_start_;
    cycle_start_ = now;
  }
  if (realtime_ && now - cycle_start_ > period_) {
    ++clock_slips_;
    s.slipped = true;
    s.late = std::chrono::duration_cast<nanoseconds>(now - cycle_start_);
    s.worth_logging = clock_slips_ <= 20 || clock_slips_ % 100 == 0;
    slipped_ += s.late;
    run_start_ += s.late;
    cycle_start_ = now;
  }
  clock_.sleep_until(cycle_start_);
  return s;
}

void LoopPacing::first_cycle_answered() noexcept {
  run_start_ = clock_.now();
}

}  // namespace pkm::plant_server
