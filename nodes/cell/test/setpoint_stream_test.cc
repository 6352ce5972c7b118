// The setpoint stream's two ends without DDS: batches cut at block boundaries, and a buffer that
// holds what they carry and refuses what is not its robot's or is malformed.
#include "setpoint_stream.h"

#include <limits>
#include <vector>

#include <gtest/gtest.h>

namespace {

using pkm::cell::SetpointBatcher;
using pkm::cell::SetpointBuffer;
namespace msg = pkm::msg;
constexpr std::uint64_t kRobot = 42;
constexpr std::uint32_t kBlock = msg::MAX_SETPOINT_BATCH;

msg::Setpoint setpoint(std::uint64_t index, std::uint32_t segment = 0, bool last = false) {
  msg::Setpoint sp;
  sp.index(index);
  sp.robot_id(kRobot);
  sp.time_s(1e-3 * static_cast<double>(index));
  sp.xd()[0] = 1e-4 * static_cast<double>(index);
  sp.segment(segment);
  sp.flags(last ? msg::SETPOINT_FLAG_LAST : 0);
  return sp;
}

struct Written {
  std::vector<msg::SetpointBatch> batches;
  void operator()(const msg::SetpointBatch& b) { batches.push_back(b); }
  std::vector<std::pair<std::uint64_t, std::uint32_t>> spans() const {  // first index, count
    std::vector<std::pair<std::uint64_t, std::uint32_t>> out;
    for (const auto& b : batches) out.emplace_back(b.samples()[0].index(), b.count());
    return out;
  }
};

TEST(SetpointBatcher, CutsAtBlocksTheRunsEndAndAJumpBack) {
  SetpointBatcher batcher(kRobot);
  Written written;
  auto write = [&](const msg::SetpointBatch& b) { written(b); };
  const std::uint64_t samples = 2 * kBlock + 5;
  for (std::uint64_t k = 0; k < kBlock + 3; ++k) batcher.add(setpoint(k), write);
  EXPECT_TRUE(batcher.has_open_batch());  // 3 of the second block wait for the block's end
  // A resume re-streams from index 10 (segment 1): the open batch goes first, then the new one
  // runs from 10 to its block's end.
  for (std::uint64_t k = 10; k < samples; ++k) batcher.add(setpoint(k, 1, k == samples - 1), write);
  EXPECT_FALSE(batcher.has_open_batch());
  using Span = std::pair<std::uint64_t, std::uint32_t>;
  const std::vector<Span> expected{
      {0, kBlock}, {kBlock, 3}, {10, kBlock - 10}, {kBlock, kBlock}, {2 * kBlock, 5}};
  EXPECT_EQ(written.spans(), expected);
  for (const auto& b : written.batches) EXPECT_EQ(b.robot_id(), kRobot);
  EXPECT_EQ(written.batches[2].samples()[0].segment(), 1u);
  EXPECT_TRUE(written.batches.back().samples()[4].flags() & msg::SETPOINT_FLAG_LAST);
}

TEST(SetpointBuffer, HoldsEverySetpointOfABatch) {
  SetpointBatcher batcher(kRobot);
  SetpointBuffer buffer(3 * kBlock, kRobot);
  auto add = [&](const msg::SetpointBatch& b) { EXPECT_TRUE(buffer.add(b)); };
  for (std::uint64_t k = 0; k < kBlock + 2; ++k) batcher.add(setpoint(k), add);
  EXPECT_TRUE(buffer.has(kBlock - 1));
  EXPECT_FALSE(buffer.has(kBlock));  // still in the open batch
  EXPECT_DOUBLE_EQ(buffer.at(7).position[0], 7e-4);
  EXPECT_TRUE(buffer.holds_window(static_cast<int>(kBlock)));
  EXPECT_FALSE(buffer.holds_window(static_cast<int>(kBlock) + 1));
}

TEST(SetpointBuffer, RefusesABatchOfAnotherRobotOrWithABadCount) {
  SetpointBuffer buffer(2 * kBlock, kRobot);
  msg::SetpointBatch b;
  b.robot_id(kRobot + 1);
  b.count(1);
  b.samples()[0] = setpoint(0);
  EXPECT_FALSE(buffer.add(b));  // the batch says another robot
  b.robot_id(kRobot);
  b.count(0);
  EXPECT_FALSE(buffer.add(b));
  b.count(kBlock + 1);  // more than the array holds: never read past it
  EXPECT_FALSE(buffer.add(b));
  EXPECT_FALSE(buffer.has(0));
  b.count(2);
  b.samples()[1] = setpoint(1);
  b.samples()[1].robot_id(kRobot + 1);  // one sample of another robot inside ours
  EXPECT_FALSE(buffer.add(b));
  EXPECT_TRUE(buffer.has(0));
  EXPECT_FALSE(buffer.has(1));
}

// An open-ended stream (a cell that stays up): a million setpoints through a ring of fixed size
// — the newest kSetpointRing are held, older ones are gone, none is read from the wrong cycle.
TEST(SetpointBuffer, AnEndlessStreamIsHeldInAFixedRing) {
  using pkm::cell::kSetpointRing;
  SetpointBuffer buffer(std::numeric_limits<long long>::max(), kRobot);
  constexpr long long kTotal = 1'000'000;
  for (long long k = 0; k < kTotal; ++k) {
    ASSERT_TRUE(buffer.add(setpoint(static_cast<std::uint64_t>(k))));
    if (k % 100'003 == 0 && k > kSetpointRing) {
      EXPECT_TRUE(buffer.has(k - kSetpointRing + 1));
      EXPECT_FALSE(buffer.has(k - kSetpointRing)) << "its slot holds cycle " << k;
      EXPECT_DOUBLE_EQ(buffer.at(k - 100).position[0], 1e-4 * static_cast<double>(k - 100));
    }
  }
  EXPECT_TRUE(buffer.has(kTotal - 1));
  EXPECT_FALSE(buffer.has(kTotal));
  // A reader joining the endless stream late: its first window is the backlog it was sent.
  SetpointBuffer late(std::numeric_limits<long long>::max(), kRobot);
  for (long long k = 500'000; k < 501'000; ++k)
    ASSERT_TRUE(late.add(setpoint(static_cast<std::uint64_t>(k))));
  EXPECT_TRUE(late.holds_window(1000));
  EXPECT_FALSE(late.holds_window(1001));
}

// A setpoint re-sent late (a reader's history replayed) never replaces the newer cycle that now
// holds its slot, and a re-timed one (newer segment) replaces its own index.
TEST(SetpointBuffer, AStaleIndexNeverReplacesTheNewerOneInItsSlot) {
  using pkm::cell::kSetpointRing;
  SetpointBuffer buffer(1'000'000, kRobot);
  ASSERT_TRUE(buffer.add(setpoint(kSetpointRing + 5)));
  ASSERT_TRUE(buffer.add(setpoint(5)));  // same slot, older
  EXPECT_TRUE(buffer.has(kSetpointRing + 5));
  EXPECT_FALSE(buffer.has(5));
  auto retimed = setpoint(kSetpointRing + 5, 1);
  retimed.xd()[0] = -1;
  ASSERT_TRUE(buffer.add(retimed));
  ASSERT_TRUE(buffer.add(setpoint(kSetpointRing + 5, 0)));  // the old reference again: ignored
  EXPECT_EQ(buffer.segment(kSetpointRing + 5), 1u);
  EXPECT_DOUBLE_EQ(buffer.at(kSetpointRing + 5).position[0], -1);
}

}  // namespace
