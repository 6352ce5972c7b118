// The MCAP writer and reader: chunked, compressed and indexed files that read back whole, a file
// cut off by a killed writer that reads up to its last chunk and is recovered, and an index that
// is checked against what it points at.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "pkm/recording/idl_text.h"
#include "pkm/recording/mcap.h"

namespace pkm::recording {
namespace {

std::filesystem::path temp(const char* name) {
  return std::filesystem::path(::testing::TempDir()) / name;
}

// A state-like payload: slowly varying doubles, as the cell's topics carry.
std::vector<std::uint8_t> payload(int k) {
  std::vector<std::uint8_t> b(8 * 12);
  for (int i = 0; i < 12; ++i) {
    const double v = std::sin(1e-3 * k + i);
    std::memcpy(b.data() + 8 * i, &v, 8);
  }
  return b;
}

// Two channels, `n` messages each, alternating; returns the writer's chunk count.
std::uint64_t write_file(const std::filesystem::path& path, int n, McapOptions options = {}) {
  McapWriter w(path, "pkm", "pkm-cell test", options);
  const auto schema = w.add_schema("pkm::msg::JointState", "omgidl", message_idl());
  const auto a = w.add_channel(schema, "cell/state", "cdr", {{"qos", "state"}});
  const auto b = w.add_channel(schema, "cell/command", "cdr");
  for (int k = 0; k < n; ++k) {
    const auto p = payload(k);
    w.write_message(a, k, 1000 + 2 * k, 500 + k, p.data(), p.size());
    w.write_message(b, k, 1001 + 2 * k, 500 + k, p.data(), p.size());
  }
  w.finish();
  return w.chunks();
}

TEST(Mcap, WrittenFileReadsBackRecordByRecord) {
  const auto path = temp("mcap_roundtrip.mcap");
  write_file(path, 100);
  const auto c = read_mcap(path);
  EXPECT_TRUE(c.leading_magic);
  EXPECT_TRUE(c.complete);
  EXPECT_FALSE(c.truncated_tail);
  EXPECT_EQ(c.error, "");
  EXPECT_EQ(c.profile, "pkm");
  ASSERT_EQ(c.schemas.size(), 1u);  // the summary's copy is not counted twice
  EXPECT_EQ(c.schemas[0].encoding, "omgidl");
  EXPECT_NE(c.schemas[0].data.find("struct JointState"), std::string::npos);
  ASSERT_EQ(c.channels.size(), 2u);
  EXPECT_EQ(c.channels[0].topic, "cell/state");
  EXPECT_EQ(c.channels[0].metadata.at("qos"), "state");
  EXPECT_EQ(c.channels[1].message_encoding, "cdr");
  ASSERT_EQ(c.messages.size(), 200u);
  EXPECT_EQ(c.messages[84].sequence, 42u);
  EXPECT_EQ(c.messages[84].log_time_ns, 1084u);
  EXPECT_EQ(c.messages[84].data, payload(42));
  EXPECT_EQ(c.chunks, 1u);
  EXPECT_EQ(c.compressions, std::vector<std::string>{"zstd"});
  ASSERT_TRUE(c.has_summary);
  EXPECT_EQ(c.statistics.message_count, 200u);
  EXPECT_EQ(c.statistics.channel_message_counts.at(1), 100u);
  EXPECT_EQ(c.statistics.message_start_time, 1000u);
  EXPECT_EQ(c.statistics.message_end_time, 1199u);
  EXPECT_EQ(c.chunk_indexes.size(), 1u);
}

TEST(Mcap, TheIndexPointsAtEveryChunkAndMessage) {
  const auto path = temp("mcap_indexed.mcap");
  const auto chunks = write_file(path, 5000, {.chunk_bytes = 64 * 1024});
  EXPECT_GT(chunks, 5u);
  const auto check = check_index(path);
  EXPECT_TRUE(check.ok) << check.error;
  EXPECT_EQ(check.chunks, chunks);
  EXPECT_EQ(check.messages, 10000u);
  EXPECT_TRUE(check.log_times_in_order);
  const auto c = read_mcap(path);
  EXPECT_EQ(c.chunks, chunks);
  EXPECT_EQ(c.messages.size(), 10000u);
}

TEST(Mcap, ZstdChunksAreSmallerThanUncompressedOnesAndReadTheSame) {
  const auto zstd = temp("mcap_zstd.mcap"), none = temp("mcap_none.mcap");
  write_file(zstd, 3000);
  write_file(none, 3000, {.compression = Compression::kNone});
  EXPECT_LT(std::filesystem::file_size(zstd), std::filesystem::file_size(none));
  EXPECT_TRUE(check_index(none).ok) << check_index(none).error;
  const auto a = read_mcap(zstd), b = read_mcap(none);
  EXPECT_EQ(b.compressions, std::vector<std::string>{""});
  ASSERT_EQ(a.messages.size(), b.messages.size());
  for (std::size_t k = 0; k < a.messages.size(); ++k)
    ASSERT_EQ(a.messages[k].data, b.messages[k].data);
}

// What SIGKILL leaves: the chunks closed so far on disk, the open one lost, maybe a chunk half
// written. It reads up to its last complete chunk; recover() makes it whole and indexed.
TEST(Mcap, AFileCutOffReadsUpToItsLastChunkAndIsRecovered) {
  const auto path = temp("mcap_killed.mcap"), copy = temp("mcap_killed_copy.mcap");
  {
    McapWriter w(path, "pkm", "pkm-cell test", {.chunk_bytes = 16 * 1024});
    const auto channel = w.add_channel(w.add_schema("S", "omgidl", "struct S {};"), "t", "cdr");
    for (int k = 0; k < 2000; ++k) {
      const auto p = payload(k);
      w.write_message(channel, k, k, k, p.data(), p.size());
    }
    w.flush();
    std::filesystem::copy_file(path, copy);
  }
  const auto whole = read_mcap(copy);
  EXPECT_FALSE(whole.complete);
  EXPECT_FALSE(whole.truncated_tail);  // the last chunk is complete: the open one never came
  EXPECT_GT(whole.messages.size(), 1000u);
  EXPECT_LT(whole.messages.size(), 2000u);
  EXPECT_FALSE(check_index(copy).ok);
  std::filesystem::resize_file(copy, std::filesystem::file_size(copy) / 2);  // into a record
  const auto cut = read_mcap(copy);
  EXPECT_TRUE(cut.truncated_tail);
  EXPECT_EQ(cut.error, "");
  EXPECT_LT(cut.messages.size(), whole.messages.size());

  const auto r = recover(copy, copy);
  EXPECT_FALSE(r.was_complete);
  EXPECT_GT(r.dropped_bytes, 0u);
  EXPECT_EQ(r.messages, cut.messages.size());
  const auto check = check_index(copy);
  EXPECT_TRUE(check.ok) << check.error;
  EXPECT_EQ(check.messages, cut.messages.size());
  const auto again = read_mcap(copy);
  EXPECT_TRUE(again.complete);
  ASSERT_EQ(again.messages.size(), cut.messages.size());
  EXPECT_EQ(again.messages.back().data, cut.messages.back().data);
  EXPECT_TRUE(recover(copy, copy).was_complete);
}

TEST(Mcap, AnIndexThatDoesNotAgreeWithTheFileIsSaidSo) {
  const auto path = temp("mcap_bad_index.mcap");
  write_file(path, 2000, {.chunk_bytes = 64 * 1024});
  // A byte in the middle of a chunk's compressed records, found by the file's own index (the
  // middle of the file can be a Message Index: where it falls depends on how well zstd packs).
  const auto index = read_mcap(path).chunk_indexes;
  ASSERT_GE(index.size(), 2u);
  const auto& chunk = index[index.size() / 2];
  const auto at = static_cast<std::streamoff>(chunk.chunk_start_offset + chunk.chunk_length / 2);
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  f.seekg(at);
  const char byte = static_cast<char>(f.get());
  f.seekp(at);
  f.put(static_cast<char>(~byte));  // a different byte, whatever it was
  f.close();
  const auto check = check_index(path);
  EXPECT_FALSE(check.ok);
  EXPECT_NE(check.error.find("chunk"), std::string::npos) << check.error;
}

TEST(Mcap, NotAnMcapFileIsSaidSo) {
  const auto path = temp("not.mcap");
  std::ofstream(path) << "hello";
  EXPECT_EQ(read_mcap(path).error, "no MCAP magic");
  EXPECT_THROW(recover(path, path), std::runtime_error);
}

}  // namespace
}  // namespace pkm::recording
