// The intra-process delivery's parts without DDS (runtime/src/local_delivery.h): the keep-last
// queue (order, dropping the oldest, many threads), and the channel (every reader gets each
// sample once, writers known to readers whenever they come, a reader removed while writers
// deliver).
#include "local_delivery.h"

#include <atomic>
#include <cstdint>
#include <set>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace {

using pkm::runtime::detail::LocalChannel;
using pkm::runtime::detail::LocalQueue;
using pkm::runtime::detail::LocalSink;

struct Record {
  std::uint64_t value;
  double padding[5];
};

TEST(LocalQueue, KeepsTheNewestInOrderAndCountsWhatItDropped) {
  LocalQueue q(4, sizeof(Record));
  for (std::uint64_t i = 0; i < 10; ++i) q.push(&i, 100 + i);  // the first 8 bytes only matter
  Record r{};
  std::uint64_t writer = 0;
  std::vector<std::uint64_t> got;
  while (q.pop(&r, writer)) {
    got.push_back(r.value);
    EXPECT_EQ(writer, 100 + r.value);
  }
  EXPECT_EQ(got, (std::vector<std::uint64_t>{6, 7, 8, 9}));
  EXPECT_EQ(q.dropped(), 6u);
  EXPECT_FALSE(q.pop(&r, writer));
}

// Keep-last 1, the loop topics' depth: a push on a full queue replaces the record (it hung a
// reader once: one cell cannot tell "full" from "free").
TEST(LocalQueue, KeepLastOneHoldsTheNewestRecordOnly) {
  LocalQueue q(1, sizeof(std::uint64_t));
  std::uint64_t v = 0, writer = 0;
  for (int round = 0; round < 3; ++round) {
    for (std::uint64_t i = 1; i <= 3; ++i) q.push(&i, i);
    ASSERT_TRUE(q.pop(&v, writer));
    EXPECT_EQ(v, 3u);
    EXPECT_EQ(writer, 3u);
    EXPECT_FALSE(q.pop(&v, writer));
  }
  EXPECT_EQ(q.dropped(), 6u);
}

// Two writers push 200 000 records each while one reader pops, at each capacity: every record
// the reader gets is whole (its two words agree), each writer's come in order, and popped +
// dropped = pushed.
class ManyWriters : public ::testing::TestWithParam<std::size_t> {};
INSTANTIATE_TEST_SUITE_P(Capacities, ManyWriters, ::testing::Values(1, 2, 8));

TEST_P(ManyWriters, AndAReaderLoseNothingUncounted) {
  struct Pair {
    std::uint64_t a, b;
  };
  LocalQueue q(GetParam(), sizeof(Pair));
  constexpr std::uint64_t kEach = 200000;
  std::atomic<int> done{0};
  auto produce = [&](std::uint64_t writer) {
    for (std::uint64_t i = 1; i <= kEach; ++i) {
      const Pair p{i, i * 3 + writer};
      q.push(&p, writer);
    }
    done.fetch_add(1);
  };
  std::thread w1(produce, 1), w2(produce, 2);
  std::uint64_t popped = 0, last[3] = {0, 0, 0};
  bool whole = true, in_order = true;
  Pair p{};
  std::uint64_t writer = 0;
  for (;;) {
    const bool finished = done.load() == 2;
    while (q.pop(&p, writer)) {
      ++popped;
      whole = whole && p.b == p.a * 3 + writer;
      in_order = in_order && p.a > last[writer];
      last[writer] = p.a;
    }
    if (finished) break;
  }
  w1.join();
  w2.join();
  EXPECT_TRUE(whole);
  EXPECT_TRUE(in_order);
  EXPECT_EQ(popped + q.dropped(), 2 * kEach);
  EXPECT_GT(popped, 0u);
}

class Sink : public LocalSink {
 public:
  void deliver(const void* record, std::uint64_t writer) noexcept override {
    values.push_back(*static_cast<const std::uint64_t*>(record) * 10 + writer);
  }
  void local_writer_matched(std::uint64_t writer, const unsigned char* guid) override {
    matched.insert(writer);
    last_guid_byte = guid[15];
  }
  void local_writer_gone(std::uint64_t writer) override {
    matched.erase(writer);
    gone.push_back(writer);
  }
  std::vector<std::uint64_t> values;
  std::set<std::uint64_t> matched;
  std::vector<std::uint64_t> gone;
  unsigned char last_guid_byte = 0;
};

TEST(LocalChannel, EveryReaderGetsEachSampleOnceAndKnowsEveryWriter) {
  LocalChannel channel;
  Sink early, late;
  channel.add_reader(&early);
  LocalChannel::WriterInfo w{7, {}};
  w.guid[15] = 0x42;
  channel.add_writer(w);
  channel.add_reader(&late);  // after the writer: told of it at once
  EXPECT_EQ(channel.readers(), 2);
  EXPECT_EQ(channel.writers(), 1);
  EXPECT_EQ(early.matched, std::set<std::uint64_t>{7});
  EXPECT_EQ(late.matched, std::set<std::uint64_t>{7});
  EXPECT_EQ(late.last_guid_byte, 0x42);
  const std::uint64_t sample = 5;
  channel.deliver(&sample, 7);
  EXPECT_EQ(early.values, std::vector<std::uint64_t>{57});
  EXPECT_EQ(late.values, std::vector<std::uint64_t>{57});
  std::array<unsigned char, 16> guid{};
  EXPECT_TRUE(channel.writer_guid(7, guid));
  EXPECT_EQ(guid[15], 0x42);
  channel.remove_writer(7);
  EXPECT_EQ(early.gone, std::vector<std::uint64_t>{7});
  EXPECT_FALSE(channel.writer_guid(7, guid));
  channel.remove_reader(&early);
  channel.deliver(&sample, 8);
  EXPECT_EQ(early.values.size(), 1u);  // removed: nothing more
  EXPECT_EQ(late.values.size(), 2u);
  channel.remove_reader(&late);
}

// A reader taken out while a writer delivers in another thread: once remove_reader returned, no
// delivery reaches it (it is destroyed right after, as an endpoint's destructor does).
TEST(LocalChannel, AReaderRemovedWhileAWriterDeliversIsNeverCalledAfter) {
  LocalChannel channel;
  struct Guarded : LocalSink {
    std::atomic<bool> removed{false};
    std::atomic<int> after{0};
    void deliver(const void*, std::uint64_t) noexcept override {
      if (removed.load()) after.fetch_add(1);
    }
    void local_writer_matched(std::uint64_t, const unsigned char*) override {}
    void local_writer_gone(std::uint64_t) override {}
  };
  std::atomic<bool> stop{false};
  const std::uint64_t sample = 1;
  std::thread writer([&] {
    while (!stop.load()) channel.deliver(&sample, 1);
  });
  for (int round = 0; round < 2000; ++round) {
    Guarded g;
    channel.add_reader(&g);
    std::this_thread::yield();
    channel.remove_reader(&g);
    g.removed.store(true);
    EXPECT_EQ(g.after.load(), 0) << "round " << round;
  }
  stop.store(true);
  writer.join();
}

TEST(LocalChannel, RefusesMoreReadersThanItHasSlots) {
  LocalChannel channel;
  std::vector<Sink> sinks(LocalChannel::kMaxReaders + 1);
  for (std::size_t i = 0; i < LocalChannel::kMaxReaders; ++i) channel.add_reader(&sinks[i]);
  EXPECT_THROW(channel.add_reader(&sinks.back()), std::runtime_error);
  for (std::size_t i = 0; i < LocalChannel::kMaxReaders; ++i) channel.remove_reader(&sinks[i]);
}

TEST(LocalChannels, OneChannelPerDomainTopicAndType) {
  using pkm::runtime::detail::local_channel;
  const auto a = local_channel(3, "cell/state", "pkm::msg::JointState");
  EXPECT_EQ(a, local_channel(3, "cell/state", "pkm::msg::JointState"));
  EXPECT_NE(a, local_channel(4, "cell/state", "pkm::msg::JointState"));
  EXPECT_NE(a, local_channel(3, "cell/command", "pkm::msg::JointState"));
  EXPECT_NE(a, local_channel(3, "cell/state", "pkm::msg::Command"));
}

}  // namespace
