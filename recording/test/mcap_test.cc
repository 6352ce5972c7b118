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

TEST(Mcap, WrittenFileReadsBackRecordByRecord) {
  const auto path = temp("mcap_roundtrip.mcap");
  {
    McapWriter w(path, "pkm", "pkm-cell test");
    const auto schema = w.add_schema("pkm::msg::JointState", "omgidl", message_idl());
    const auto channel = w.add_channel(schema, "cell/state", "cdr", {{"qos", "state"}});
    for (std::uint32_t k = 0; k < 100; ++k) {
      const std::uint8_t payload[5] = {0, 1, 0, 0, static_cast<std::uint8_t>(k)};
      w.write_message(channel, k, 1000 + k, 2000 + k, payload, sizeof payload);
    }
  }
  const auto c = read_mcap(path);
  EXPECT_TRUE(c.leading_magic);
  EXPECT_TRUE(c.complete);
  EXPECT_FALSE(c.truncated_tail);
  EXPECT_EQ(c.error, "");
  EXPECT_EQ(c.profile, "pkm");
  ASSERT_EQ(c.schemas.size(), 1u);
  EXPECT_EQ(c.schemas[0].encoding, "omgidl");
  EXPECT_NE(c.schemas[0].data.find("struct JointState"), std::string::npos);
  ASSERT_EQ(c.channels.size(), 1u);
  EXPECT_EQ(c.channels[0].topic, "cell/state");
  EXPECT_EQ(c.channels[0].message_encoding, "cdr");
  ASSERT_EQ(c.messages.size(), 100u);
  EXPECT_EQ(c.messages[42].sequence, 42u);
  EXPECT_EQ(c.messages[42].log_time_ns, 1042u);
  EXPECT_EQ(c.messages[42].data.back(), 42);
}

TEST(Mcap, CutFileKeepsEveryCompleteRecord) {
  const auto path = temp("mcap_cut.mcap");
  {
    McapWriter w(path, "pkm", "pkm-cell test");
    const auto channel = w.add_channel(w.add_schema("S", "omgidl", "struct S {};"), "t", "cdr");
    const std::uint8_t payload[16] = {};
    for (int k = 0; k < 10; ++k) w.write_message(channel, k, k, k, payload, sizeof payload);
  }
  const auto size = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, size - 60);  // trailer is 50 bytes: cut into the last message
  const auto c = read_mcap(path);
  EXPECT_TRUE(c.leading_magic);
  EXPECT_FALSE(c.complete);
  EXPECT_TRUE(c.truncated_tail);
  EXPECT_EQ(c.error, "");
  EXPECT_EQ(c.messages.size(), 9u);  // the 10th message record was cut
}

TEST(Mcap, NotAnMcapFileIsSaidSo) {
  const auto path = temp("not.mcap");
  std::ofstream(path) << "hello";
  EXPECT_EQ(read_mcap(path).error, "no MCAP magic");
}

}  // namespace
}  // namespace pkm::recording
