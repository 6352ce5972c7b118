// The plant's latency histogram against the exact percentiles of the same samples.
#include "pkm/plant_server/latency_histogram.h"

#include <algorithm>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace pkm::plant_server {
namespace {

double exact(std::vector<std::int64_t> ns, double q) {  // as a sorted list gives it, in µs
  std::sort(ns.begin(), ns.end());
  return ns[std::min(ns.size() - 1, static_cast<std::size_t>(q * ns.size()))] * 1e-3;
}

TEST(LatencyHistogram, PercentilesAreTheSortedSamplesToTheMicrosecond) {
  std::mt19937 rng(7);
  std::lognormal_distribution<double> latency(std::log(60e3), 0.5);  // ~60 µs, a long tail
  std::vector<std::int64_t> ns;
  LatencyHistogram h;
  for (int i = 0; i < 20'000; ++i) {
    ns.push_back(static_cast<std::int64_t>(latency(rng)));
    h.add(ns.back());
  }
  h.add(-1);  // a cycle without a command: not a latency
  const auto s = h.summary();
  EXPECT_EQ(s.count, 20'000);
  EXPECT_NEAR(s.median_us, exact(ns, 0.5), 0.5);
  EXPECT_NEAR(s.p99_us, exact(ns, 0.99), 0.5);
  EXPECT_NEAR(s.p999_us, exact(ns, 0.999), 0.5);
  EXPECT_DOUBLE_EQ(s.max_us, *std::max_element(ns.begin(), ns.end()) * 1e-3);
}

TEST(LatencyHistogram, BeyondItsRangeALatencyStillCountsAndMakesTheMaximum) {
  LatencyHistogram h(1000);  // 1 ms of bins
  for (int i = 0; i < 9; ++i) h.add(10'000);
  h.add(250'000'000);  // a 250 ms stall
  const auto s = h.summary();
  EXPECT_EQ(s.count, 10);
  EXPECT_DOUBLE_EQ(s.median_us, 10.5);
  EXPECT_DOUBLE_EQ(s.max_us, 250'000.0);
  EXPECT_GT(s.p999_us, 999.0);  // in the last bin, not lost
  EXPECT_EQ(LatencyHistogram().summary().count, 0);
  EXPECT_THROW(LatencyHistogram(0), std::invalid_argument);
}

}  // namespace
}  // namespace pkm::plant_server
