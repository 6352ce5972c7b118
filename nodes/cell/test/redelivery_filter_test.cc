// The recorder's filter of samples DDS handed over twice, without DDS.
#include "redelivery_filter.h"

#include <vector>

#include <gtest/gtest.h>

namespace {

using pkm::cell::RedeliveryFilter;
using Bytes = std::vector<std::uint8_t>;

bool first(RedeliveryFilter& f, std::uint64_t writer, const Bytes& b) {
  return f.first_delivery(writer, b.data(), b.size());
}

TEST(RedeliveryFilter, TheSameWritersSameBytesAgainAreARepeat) {
  RedeliveryFilter f(16);
  const Bytes batch_736 = {7, 3, 6, 0, 1}, batch_752 = {7, 5, 2, 0, 1};
  EXPECT_TRUE(first(f, 1, batch_736));  // the live copy
  EXPECT_TRUE(first(f, 1, batch_752));
  EXPECT_FALSE(first(f, 1, batch_736));  // the historical copy of the same write
  EXPECT_EQ(f.repeats(), 1);
}

TEST(RedeliveryFilter, AnotherWritersSameBytesAndOneByteMoreAreNew) {
  RedeliveryFilter f(16);
  const Bytes a = {1, 2, 3}, longer = {1, 2, 3, 0}, empty = {};
  EXPECT_TRUE(first(f, 1, a));
  EXPECT_TRUE(first(f, 2, a));  // two trajectories may publish equal batches
  EXPECT_TRUE(first(f, 1, longer));
  EXPECT_TRUE(first(f, 1, empty));
  EXPECT_FALSE(first(f, 1, empty));
  EXPECT_EQ(f.repeats(), 1);
}

TEST(RedeliveryFilter, ARepeatOlderThanWhatItRemembersPasses) {
  RedeliveryFilter f(3);
  const Bytes a = {1}, b = {2}, c = {3}, d = {4};
  EXPECT_TRUE(first(f, 1, a));
  EXPECT_TRUE(first(f, 1, b));
  EXPECT_TRUE(first(f, 1, c));
  EXPECT_FALSE(first(f, 1, a));  // still among the last three
  EXPECT_TRUE(first(f, 1, d));   // a is forgotten now
  EXPECT_TRUE(first(f, 1, a));
  EXPECT_FALSE(first(f, 1, c));
  EXPECT_EQ(f.repeats(), 2);
}

TEST(RedeliveryFilter, RemembersAtLeastOneSample) {
  EXPECT_THROW(RedeliveryFilter(0), std::invalid_argument);
}

}  // namespace
