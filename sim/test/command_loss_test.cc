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

// A command as the link sees it: the state it answers.
struct Cmd {
  long long seq = -1;
};
Cmd cmd(long long seq) {
  return {seq};
}

// Which command reaches the drives each cycle: the cycle's own, a late one, a delayed one at its
// age — never one older than the last applied nor than the drives would hold.
TEST(CommandLink, WithoutLossesTheCyclesOwnOrALateCommandIsTaken) {
  CommandLink<Cmd> link({}, 1e-3, 10);
  Cmd c = cmd(0);
  auto t = link.take(0, c.seq, true, false, c);
  EXPECT_TRUE(t.answered);
  EXPECT_EQ(link.applied_seq(), 0);
  c = cmd(1);  // cycle 2's own did not come: the late answer to 1, one cycle old
  t = link.take(2, c.seq, false, true, c);
  EXPECT_TRUE(t.late);
  EXPECT_EQ(t.age, 1);
  EXPECT_EQ(link.applied_seq(), 1);
  t = link.take(3, c.seq, false, false, c);  // nothing: the drives hold
  EXPECT_FALSE(t.answered || t.late);
  EXPECT_EQ(link.oldest(30), 20);
}

// A constant three-cycle delay: cycle k's command reaches the drives at k + 3, at age 3; the
// first three cycles after the start hold. A seeded model: the same every run.
TEST(CommandLink, ADelayedCommandArrivesLaterAndRunsAtItsAge) {
  CommandLossSpec spec;
  spec.delay_cycles = 3;
  spec.delay_probability = 1.0;
  CommandLink<Cmd> link(spec, 1e-3, 10);
  Cmd c = cmd(0);
  EXPECT_TRUE(link.take(0, c.seq, true, false, c).answered) << "cycle 0 is never lost";
  for (long long k = 1; k < 20; ++k) {
    c = cmd(k);
    const auto t = link.take(k, c.seq, true, false, c);
    EXPECT_FALSE(t.answered) << k;
    if (k < 4) {
      EXPECT_FALSE(t.late) << k;
    } else {
      ASSERT_TRUE(t.late) << k;
      EXPECT_EQ(t.age, 3);
      EXPECT_EQ(c.seq, k - 3);
      EXPECT_EQ(link.applied_seq(), k - 3);
    }
  }
}

// A delay longer than the drives hold a command: never applied.
TEST(CommandLink, NoCommandOlderThanTheDrivesWouldHoldOne) {
  CommandLossSpec spec;
  spec.delay_cycles = 5;
  spec.delay_probability = 1.0;
  CommandLink<Cmd> link(spec, 1e-3, 4);
  for (long long k = 0; k < 20; ++k) {
    Cmd c = cmd(k);
    const auto t = link.take(k, c.seq, true, false, c);
    if (k > 0) {
      EXPECT_FALSE(t.answered || t.late) << k;
    }
  }
}

}  // namespace
}  // namespace pkm::sim
