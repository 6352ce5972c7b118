#include "pkm/plant_server/latency_histogram.h"

#include <algorithm>
#include <stdexcept>

namespace pkm::plant_server {

LatencyHistogram::LatencyHistogram(int range_us) {
  if (range_us < 1) throw std::invalid_argument("LatencyHistogram: range_us must be ≥ 1");
  bins_.assign(static_cast<std::size_t>(range_us), 0);
}

void LatencyHistogram::add(std::int64_t latency_ns) noexcept {
  if (latency_ns < 0) return;
  const auto bin = std::min<std::int64_t>(latency_ns / 1000, std::int64_t(bins_.size()) - 1);
  ++bins_[static_cast<std::size_t>(bin)];
  ++count_;
  max_ns_ = std::max(max_ns_, latency_ns);
}

double LatencyHistogram::quantile_us(double q) const {
  const auto rank = std::min<long long>(count_ - 1, static_cast<long long>(q * count_));
  long long below = 0;
  for (std::size_t b = 0; b < bins_.size(); ++b) {
    below += bins_[b];
    if (below > rank) return std::min(static_cast<double>(b) + 0.5, max_ns_ * 1e-3);
  }
  return max_ns_ * 1e-3;
}

LatencySummary LatencyHistogram::summary() const {
  LatencySummary s;
  s.count = count_;
  if (count_ == 0) return s;
  s.median_us = quantile_us(0.5);
  s.p99_us = quantile_us(0.99);
  s.p999_us = quantile_us(0.999);
  s.max_us = max_ns_ * 1e-3;
  return s;
}

}  // namespace pkm::plant_server
