// periodic_loop_bench: the host's own floor for a periodic loop (a benchmark, not a test). One
// thread wakes at absolute times start + k·period (as the plant does) and records how late each
// wake-up was; nothing else runs. On a virtual machine whose vCPUs the host deschedules, this
// shows stalls of tens of milliseconds that no node of the cell can avoid: read the cell's
// deadline misses against it, measured in the same run (bench/cell_latency.sh does).
//
//   periodic_loop_bench [--rate HZ] [--seconds S] [--priority P] [--spin]
//     --priority P   SCHED_FIFO P (default 80, as the plant; 0: the default scheduler)
//     --spin         busy-wait instead of sleeping (separates timer wake-up from vCPU stalls)
// Prints one line: median, p99, p99.9, max lateness (µs), wake-ups later than one period, and
// stalls (runs of consecutive late wake-ups counted once) with the longest.
#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

int main(int argc, char** argv) {
  double rate_hz = 1000, seconds = 10;
  int priority = 80;
  bool spin = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--rate" && has_value)
      rate_hz = std::atof(argv[++i]);
    else if (a == "--seconds" && has_value)
      seconds = std::atof(argv[++i]);
    else if (a == "--priority" && has_value)
      priority = std::atoi(argv[++i]);
    else if (a == "--spin")
      spin = true;
    else {
      std::fprintf(stderr, "periodic_loop_bench: unknown argument '%s'\n", a.c_str());
      return 2;
    }
  }
  if (priority > 0) {
    sched_param p{};
    p.sched_priority = priority;
    if (sched_setscheduler(0, SCHED_FIFO, &p) != 0)
      std::fprintf(stderr, "periodic_loop_bench: SCHED_FIFO %d: %s (default scheduler)\n", priority,
                   std::strerror(errno));
  }
  using Clock = std::chrono::steady_clock;
  const auto period = std::chrono::nanoseconds(static_cast<long long>(1e9 / rate_hz));
  const int cycles = static_cast<int>(seconds * rate_hz);
  std::vector<double> late_us(static_cast<std::size_t>(cycles));
  const auto start = Clock::now();
  for (int k = 1; k <= cycles; ++k) {
    const auto at = start + k * period;
    if (spin)
      while (Clock::now() < at) {
      }
    else
      std::this_thread::sleep_until(at);
    late_us[k - 1] = std::chrono::duration<double, std::micro>(Clock::now() - at).count();
  }
  const double period_us = 1e6 / rate_hz;
  int late = 0, stalls = 0;
  double longest_ms = 0;
  for (int k = 0; k < cycles; ++k) {
    if (late_us[k] <= period_us) continue;
    ++late;
    if (k == 0 || late_us[k - 1] <= period_us) ++stalls;  // a stall's first late wake-up
    longest_ms = std::max(longest_ms, late_us[k] * 1e-3);
  }
  std::vector<double> sorted = late_us;
  std::sort(sorted.begin(), sorted.end());
  auto at = [&](double q) { return sorted[static_cast<std::size_t>(q * (sorted.size() - 1))]; };
  std::printf(
      "periodic loop %.0f Hz, %s, %s: lateness median %.1f us, p99 %.1f us, p99.9 %.1f us, max "
      "%.1f us; %d of %d wake-ups more than a period late, in %d stalls (longest %.1f ms)\n",
      rate_hz, priority > 0 ? ("SCHED_FIFO " + std::to_string(priority)).c_str() : "SCHED_OTHER",
      spin ? "spinning" : "sleeping", at(0.5), at(0.99), at(0.999), sorted.back(), late, cycles,
      stalls, longest_ms);
  return 0;
}
