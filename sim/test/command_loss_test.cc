// The seeded model of commands lost on the way to the drives.
#include <gtest/gtest.h>

#include "pkm/sim/loop_parts.h"

namespace pkm::sim {
namespace {

TEST(CommandLoss, IsASeededSequenceWithItsBurstsWhereSaid) {
  CommandLossSpec spec;
  spec.drop_probability = 0.02;
  spec.burst_cycles = 40;
  spec.burst_every_s = 2.0;
  spec.seed = 7;
  CommandLoss a(spec, 1e-3), b(spec, 1e-3);
  long long random = 0, differ = 0;
  spec.seed = 8;
  CommandLoss other(spec, 1e-3);
  for (long long k = 1; k < 10000; ++k) {
    const bool lost = a.lost(k);
    EXPECT_EQ(lost, b.lost(k)) << k;
    differ += lost != other.lost(k);
    const bool in_burst = k >= 2000 && k % 2000 < 40;
    if (in_burst) {
      EXPECT_TRUE(lost) << k;
    }
    random += !in_burst && lost;
  }
  // 2 % of the ~9 840 cycles outside the bursts: 197 expected, a 5σ band.
  EXPECT_GT(random, 197 - 70);
  EXPECT_LT(random, 197 + 70);
  EXPECT_GT(differ, 100);  // another seed, another sequence
  EXPECT_EQ(a.lost_count(), random + 4 * 40);
  CommandLoss none;
  for (long long k = 1; k < 1000; ++k) EXPECT_FALSE(none.lost(k));
}

}  // namespace
}  // namespace pkm::sim
