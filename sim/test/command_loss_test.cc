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
    const bool lost = a.fate(k) == CommandFate::kLost;
    EXPECT_EQ(lost, b.fate(k) == CommandFate::kLost) << k;
    differ += lost != (other.fate(k) == CommandFate::kLost);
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
  for (long long k = 1; k < 1000; ++k) EXPECT_EQ(none.fate(k), CommandFate::kOnTime);
}

// Delays are a second seeded sequence: adding one leaves every drop where it was; a delayed
// command is neither lost nor on time.
TEST(CommandLoss, DelaysAreTheirOwnSequenceAndLeaveTheDropsWhereTheyWere) {
  CommandLossSpec drops;
  drops.drop_probability = 0.02;
  drops.seed = 5;
  CommandLossSpec both = drops;
  both.delay_cycles = 3;
  both.delay_probability = 0.1;
  CommandLoss a(drops, 1e-3), b(both, 1e-3);
  long long delayed = 0;
  for (long long k = 1; k < 10000; ++k) {
    const CommandFate fa = a.fate(k), fb = b.fate(k);
    EXPECT_EQ(fa == CommandFate::kLost, fb == CommandFate::kLost) << k;
    delayed += fb == CommandFate::kDelayed;
  }
  // 10 % of the ~9 800 not dropped: 980 expected, a 5σ band.
  EXPECT_GT(delayed, 980 - 150);
  EXPECT_LT(delayed, 980 + 150);
  EXPECT_EQ(b.delayed_count(), delayed);
  both.delay_probability = 1.0;  // a constant transport delay: every command
  CommandLoss every(both, 1e-3);
  for (long long k = 1; k < 100; ++k) EXPECT_NE(every.fate(k), CommandFate::kOnTime) << k;
}

// A delayed command arrives `delay` cycles after it was sent, once, and only if it answers a newer
// state than the one last applied.
TEST(CommandDelayLine, DeliversEachCommandOnceOnTheCycleItArrivesIfNewer) {
  CommandDelayLine<int> line(3);
  int c = 0;
  long long seq = 0;
  line.put(10, 10, 110);
  line.put(11, 11, 111);
  EXPECT_FALSE(line.take(12, -1, c, seq));
  ASSERT_TRUE(line.take(13, -1, c, seq));
  EXPECT_EQ(c, 110);
  EXPECT_EQ(seq, 10);
  EXPECT_FALSE(line.take(13, -1, c, seq)) << "taken once";
  EXPECT_FALSE(line.take(14, 12, c, seq)) << "older than the command applied since";
  line.put(20, 20, 120);
  for (long long k = 21; k < 23; ++k) EXPECT_FALSE(line.take(k, -1, c, seq));
  ASSERT_TRUE(line.take(23, 19, c, seq));
  EXPECT_EQ(c, 120);
}

}  // namespace
}  // namespace pkm::sim
