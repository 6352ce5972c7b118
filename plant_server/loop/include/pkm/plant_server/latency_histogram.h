#pragma once
// The state→command latency of a run, as the plant measures it (state k sent → command k in),
// kept as a histogram of 1 µs bins: bounded memory however long the run (a cell that stays up),
// nothing allocated per cycle, and percentiles to the microsecond at the end. The plant reports
// them in its RunResult, so `pkmctl launch` knows them for a plant on any host.
#include <cstdint>
#include <vector>

namespace pkm::plant_server {

struct LatencySummary {
  long long count = 0;  ///< cycles whose command arrived
  double median_us = 0, p99_us = 0, p999_us = 0, max_us = 0;
};

class LatencyHistogram {
 public:
  /// Bins of 1 µs up to `range_us`; a longer latency counts in the last bin (its exact value
  /// still makes the maximum).
  explicit LatencyHistogram(int range_us = 100'000);
  /// RT. One cycle's latency (ns); a negative one (no command) is not a latency.
  void add(std::int64_t latency_ns) noexcept;
  /// The percentiles as a sorted list of every sample would give them (the value at index
  /// floor(q·n), n the count), to the bin: a bin's centre, the maximum exact.
  LatencySummary summary() const;

 private:
  double quantile_us(double q) const;
  std::vector<std::uint32_t> bins_;
  long long count_ = 0;
  std::int64_t max_ns_ = 0;
};

}  // namespace pkm::plant_server
