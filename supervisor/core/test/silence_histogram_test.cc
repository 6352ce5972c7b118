#include "pkm/supervisor/silence_histogram.h"

#include <gtest/gtest.h>

namespace pkm::supervisor {
namespace {

// Feeds one episode: the active falls 1, 2, …, `length` states behind, then answers again.
void episode(SilenceHistogram& h, long long after_seq, long long length, bool standby = true) {
  for (long long k = 1; k <= length; ++k) h.observe(after_seq + k, k, standby);
  h.observe(after_seq + length + 1, 0, standby);
}

TEST(SilenceHistogram, CountsEachEpisodeOnceByItsLongestSilence) {
  SilenceHistogram h(100);
  episode(h, 500, 4);
  episode(h, 900, 12);
  episode(h, 1500, 2);
  const auto& s = h.steady();
  EXPECT_EQ(s.episodes, 3);
  EXPECT_EQ(s.longest, 12);
  EXPECT_EQ(s.longest_at, 900);
  // at least 2, 3, 5, 10, 20, …
  EXPECT_EQ(s.at_least[0], 3);
  EXPECT_EQ(s.at_least[1], 2);
  EXPECT_EQ(s.at_least[2], 1);
  EXPECT_EQ(s.at_least[3], 1);
  EXPECT_EQ(s.at_least[4], 0);
  EXPECT_EQ(h.startup().episodes, 0);
}

TEST(SilenceHistogram, TheNormalWaitForAnAnswerIsNoEpisode) {
  SilenceHistogram h;
  for (long long k = 1; k < 1000; ++k) {
    h.observe(k, 1, true);  // the state arrived, its answer not yet
    h.observe(k, 0, true);  // answered
  }
  h.close();
  EXPECT_EQ(h.steady().episodes, 0);
}

TEST(SilenceHistogram, ASilenceOfTheWholeHostIsNoEpisode) {
  // No standby answers fresher states: nothing a failover could act on.
  SilenceHistogram h;
  episode(h, 100, 30, false);
  EXPECT_EQ(h.steady().episodes, 0);
}

TEST(SilenceHistogram, StartUpEpisodesAreCountedApart) {
  SilenceHistogram h(1000);
  episode(h, 40, 3);
  episode(h, 998, 7);  // began inside the start-up window
  episode(h, 1000, 5);
  EXPECT_EQ(h.startup().episodes, 2);
  EXPECT_EQ(h.startup().longest, 7);
  EXPECT_EQ(h.steady().episodes, 1);
  EXPECT_EQ(h.steady().longest, 5);
}

TEST(SilenceHistogram, AnEpisodeStillOpenAtTheEndIsClosedOnce) {
  SilenceHistogram h;
  for (long long k = 1; k <= 6; ++k) h.observe(200 + k, k, true);
  h.close();
  h.close();
  EXPECT_EQ(h.steady().episodes, 1);
  EXPECT_EQ(h.steady().longest, 6);
}

}  // namespace
}  // namespace pkm::supervisor
