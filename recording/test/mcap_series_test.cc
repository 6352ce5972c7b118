#include "pkm/recording/mcap_series.h"

#include <filesystem>

#include <gtest/gtest.h>

namespace pkm::recording {
namespace {

std::filesystem::path fresh_dir(const char* name) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// 1 000 messages of 100 bytes, 1 ms apart, on two channels.
std::uint64_t write_run(McapSeries& s) {
  const auto a = s.add_channel(s.add_schema("A", "omgidl", "struct A {};"), "cell/a", "cdr");
  const auto b =
      s.add_channel(s.add_schema("B", "omgidl", "struct B {};"), "cell/b", "cdr", {{"qos", "b"}});
  std::uint8_t payload[100] = {};
  for (std::uint32_t k = 0; k < 1000; ++k) {
    payload[0] = static_cast<std::uint8_t>(k);
    s.write_message(k % 2 ? b : a, k, 1'000'000'000ull + k * 1'000'000ull, 0, payload,
                    sizeof payload);
  }
  s.finish();
  return s.messages();
}

// Every file complete and alone readable: both schemas and channels, under the same ids.
std::vector<std::uint32_t> read_series(const std::vector<std::filesystem::path>& files) {
  std::vector<std::uint32_t> sequences;
  for (const auto& f : files) {
    const auto c = read_mcap(f);
    EXPECT_TRUE(c.complete) << f;
    EXPECT_EQ(c.error, "") << f;
    EXPECT_EQ(c.profile, "pkm") << f;
    EXPECT_EQ(c.schemas.size(), 2u) << f;
    EXPECT_EQ(c.channels.size(), 2u) << f;
    if (c.channels.size() == 2u) {
      EXPECT_EQ(c.channels[1].topic, "cell/b");
      EXPECT_EQ(c.channels[1].schema_id, c.schemas[1].id);
    }
    EXPECT_FALSE(c.messages.empty()) << f;
    for (const auto& m : c.messages) {
      EXPECT_EQ(m.channel_id, m.sequence % 2) << "message " << m.sequence << " in " << f;
      sequences.push_back(m.sequence);
    }
  }
  return sequences;
}

void expect_every_message_once(const std::vector<std::uint32_t>& sequences) {
  ASSERT_EQ(sequences.size(), 1000u);
  for (std::uint32_t k = 0; k < 1000; ++k) ASSERT_EQ(sequences[k], k);
}

TEST(McapSeries, WithoutAPolicyItIsOneFileAtThePath) {
  const auto dir = fresh_dir("series_one");
  McapSeries s(dir / "run.mcap", "pkm", "test");
  EXPECT_EQ(write_run(s), 1000u);
  ASSERT_EQ(s.files().size(), 1u);
  EXPECT_EQ(s.files()[0], dir / "run.mcap");
  EXPECT_EQ(series_files(dir / "run.mcap"), s.files());
  expect_every_message_once(read_series(s.files()));
}

TEST(McapSeries, SplitBySizeEveryFileCompleteAndNoMessageLostOrTwice) {
  const auto dir = fresh_dir("series_size");
  McapSeries s(dir / "run.mcap", "pkm", "test", {.max_bytes = 20'000},
               {.compression = Compression::kNone});
  write_run(s);
  // 1 000 records of 100 + 29 bytes and their 16-byte index entries: 145 kB in files that end
  // with the record reaching 20 kB, then the summary (< 1 kB).
  ASSERT_EQ(s.files().size(), 8u);
  EXPECT_EQ(s.files()[0], dir / "run_0000.mcap");
  EXPECT_EQ(s.files()[7], dir / "run_0007.mcap");
  for (std::size_t i = 0; i + 1 < s.files().size(); ++i) {
    EXPECT_GE(std::filesystem::file_size(s.files()[i]), 20'000u);
    EXPECT_LT(std::filesystem::file_size(s.files()[i]), 20'000u + 145 + 1000);
    EXPECT_TRUE(check_index(s.files()[i]).ok) << s.files()[i];
  }
  EXPECT_EQ(series_files(dir / "run.mcap"), s.files());
  expect_every_message_once(read_series(s.files()));
}

// Compressed, the bound is on the bytes before compression: the files on disk are smaller.
TEST(McapSeries, SplitBySizeOfCompressedFilesBoundsEachFile) {
  const auto dir = fresh_dir("series_size_zstd");
  McapSeries s(dir / "run.mcap", "pkm", "test", {.max_bytes = 20'000});
  write_run(s);
  ASSERT_EQ(s.files().size(), 8u);
  for (const auto& f : s.files()) EXPECT_LT(std::filesystem::file_size(f), 20'000u) << f;
  expect_every_message_once(read_series(s.files()));
}

TEST(McapSeries, SplitByTimeByTheMessagesLogTime) {
  const auto dir = fresh_dir("series_time");
  McapSeries s(dir / "rec.mcap", "pkm", "test", {.max_seconds = 0.25});
  write_run(s);  // 1 s of messages: 250 per file
  ASSERT_EQ(s.files().size(), 4u);
  for (const auto& f : s.files()) EXPECT_EQ(read_mcap(f).messages.size(), 250u) << f;
  expect_every_message_once(read_series(s.files()));
}

// A latched channel (which controller drives) said once at the start: every later file starts
// with its newest message, and the files still split by their own messages' times.
TEST(McapSeries, EveryFileStartsWithTheLatchedChannelsNewestMessage) {
  const auto dir = fresh_dir("series_latched");
  McapSeries s(dir / "run.mcap", "pkm", "test", {.max_seconds = 1});
  const auto schema = s.add_schema("A", "omgidl", "struct A {};");
  const auto active = s.add_channel(schema, "cell/active", "cdr");
  const auto state = s.add_channel(schema, "cell/state", "cdr");
  s.latch(active);
  const std::uint8_t first[1] = {1}, second[1] = {2}, payload[8] = {};
  s.write_message(active, 0, 0, 0, first, 1);
  for (std::uint32_t k = 0; k < 3000; ++k) {
    if (k == 1500) s.write_message(active, 1, k * 1'000'000ull, 0, second, 1);
    s.write_message(state, k, k * 1'000'000ull, 0, payload, sizeof payload);
  }
  s.finish();
  EXPECT_EQ(s.messages(), 3002u);
  ASSERT_EQ(s.files().size(), 3u);  // 0–0.999 s, 1–1.999 s, 2–2.999 s
  for (std::size_t i = 0; i < 3; ++i) {
    const auto c = read_mcap(s.files()[i]);
    ASSERT_FALSE(c.messages.empty());
    EXPECT_EQ(c.messages[0].channel_id, active) << s.files()[i];
    EXPECT_EQ(c.messages[0].data[0], i < 2 ? 1 : 2) << s.files()[i];
    std::size_t states = 0;
    for (const auto& m : c.messages) states += m.channel_id == state;
    EXPECT_EQ(states, 1000u) << s.files()[i];
  }
}

TEST(McapSeries, AnEarlierFileIsCompleteWhileTheNextIsWritten) {
  const auto dir = fresh_dir("series_open");
  // A chunk closes at every flush (chunk_age 0): each flushed message is on disk.
  McapSeries s(dir / "run.mcap", "pkm", "test", {.max_bytes = 5'000},
               {.chunk_age = std::chrono::milliseconds(0)});
  const auto a = s.add_channel(s.add_schema("A", "omgidl", "struct A {};"), "cell/a", "cdr");
  std::uint8_t payload[100] = {};
  for (std::uint32_t k = 0; k < 60; ++k) s.write_message(a, k, k, 0, payload, sizeof payload);
  s.flush();
  ASSERT_EQ(s.files().size(), 2u);
  EXPECT_TRUE(read_mcap(s.files()[0]).complete);  // a crash now loses none of it
  const auto open = read_mcap(s.files()[1]);
  EXPECT_FALSE(open.complete);
  EXPECT_EQ(open.error, "");
  EXPECT_EQ(read_mcap(s.files()[0]).messages.size() + open.messages.size(), 60u);
}

}  // namespace
}  // namespace pkm::recording
