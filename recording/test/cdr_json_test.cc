// CDR as JSON from the IDL text alone: every message type of the cell, serialized by the DDS type
// support, decodes to its values by field name; malformed IDL and truncated samples are errors.
#include <cmath>

#include <gtest/gtest.h>

#include <pkm/msg/pkm_msgs.h>

#include "pkm/recording/cdr_json.h"
#include "pkm/recording/idl_text.h"
#include "pkm/runtime/message_traits.h"

namespace {

using pkm::recording::IdlTypes;

TEST(CdrJson, AStateDecodesByFieldNameFromTheIdlAlone) {
  const IdlTypes types(pkm::recording::message_idl());
  EXPECT_TRUE(types.has_struct("pkm::msg::JointState"));
  EXPECT_EQ(types.structs().size(), 16u);  // 13, MotionGoal, GoalPoint, GoalStatus
  pkm::msg::JointState s;
  s.seq(1234567890123ull);
  s.stamp_ns(-5);
  s.sim_time_s(0.25);
  s.actuator_count(3);
  s.pose_count(4);
  s.flags(pkm::msg::STATE_FLAG_TORQUE_ON);
  s.q()[1] = -0.5;
  s.qdot()[2] = std::nan("");
  s.x()[3] = INFINITY;
  std::vector<std::uint8_t> bytes;
  ASSERT_TRUE(pkm::runtime::serialize(s, bytes));
  std::string error;
  const std::string json =
      types.to_json("pkm::msg::JointState", bytes.data(), bytes.size(), &error);
  EXPECT_EQ(error, "");
  EXPECT_EQ(json.rfind("{\"seq\": 1234567890123, \"stamp_ns\": -5, \"sim_time_s\": 0.25, ", 0), 0u)
      << json;
  EXPECT_NE(json.find("\"actuator_count\": 3, \"pose_count\": 4, \"flags\": 2, "),
            std::string::npos)
      << json;
  EXPECT_NE(json.find("\"q\": [0, -0.5, 0, 0, 0, 0]"), std::string::npos) << json;
  EXPECT_NE(json.find("\"qdot\": [0, 0, \"NaN\", 0, 0, 0]"), std::string::npos) << json;
  EXPECT_NE(json.find("\"x\": [0, 0, 0, \"Infinity\"]"), std::string::npos) << json;
  // Cut short anywhere: an error, never a made-up value.
  for (std::size_t n = 0; n < bytes.size(); n += 7)
    EXPECT_EQ(types.to_json("pkm::msg::JointState", bytes.data(), n), "") << n;
}

TEST(CdrJson, StringsEnumsAndKeysOfAnEvent) {
  const IdlTypes types(pkm::recording::message_idl());
  pkm::msg::Event e;
  e.node("supervisor");
  e.seq(42);
  e.reason(pkm::msg::REASON_DEADLINE_MISSED);
  e.stop(pkm::msg::STOP_CAT1);
  e.actuator(-1);
  e.value(std::nan(""));
  e.text("controller \"c0\" lost");
  std::vector<std::uint8_t> bytes;
  ASSERT_TRUE(pkm::runtime::serialize(e, bytes));
  const std::string json = types.to_json("pkm::msg::Event", bytes.data(), bytes.size());
  EXPECT_NE(json.find("\"node\": \"supervisor\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"reason\": \"REASON_DEADLINE_MISSED\", \"stop\": \"STOP_CAT1\", "
                      "\"actuator\": -1, \"value\": \"NaN\""),
            std::string::npos)
      << json;
  EXPECT_NE(json.find("\"text\": \"controller \\\"c0\\\" lost\""), std::string::npos) << json;
}

TEST(CdrJson, ABatchShowsEverySetpointInIt) {
  const IdlTypes types(pkm::recording::message_idl());
  pkm::msg::SetpointBatch b;
  b.count(2);
  b.samples()[1].index(4711);
  b.samples()[1].xd()[2] = 0.25;
  std::vector<std::uint8_t> bytes;
  ASSERT_TRUE(pkm::runtime::serialize(b, bytes));
  const std::string json = types.to_json("pkm::msg::SetpointBatch", bytes.data(), bytes.size());
  EXPECT_NE(json.find("\"count\": 2"), std::string::npos) << json;
  EXPECT_NE(json.find("\"index\": 4711"), std::string::npos) << json;
  EXPECT_NE(json.find("0.25"), std::string::npos) << json;
}

TEST(CdrJson, EveryMessageTypeDecodesToTheEnd) {
  const IdlTypes types(pkm::recording::message_idl());
  std::vector<std::uint8_t> bytes;
  auto check = [&](const auto& sample) {
    using Msg = std::decay_t<decltype(sample)>;
    ASSERT_TRUE(pkm::runtime::serialize(sample, bytes));
    std::string error;
    const auto name = pkm::runtime::type_name<Msg>();
    const auto json = types.to_json(name, bytes.data(), bytes.size(), &error);
    EXPECT_FALSE(json.empty()) << name << ": " << error;
  };
  check(pkm::msg::Setpoint{});
  check(pkm::msg::SetpointBatch{});
  check(pkm::msg::Effort{});
  check(pkm::msg::Command{});
  check(pkm::msg::NodeStatus{});
  check(pkm::msg::Rejection{});
  check(pkm::msg::RunResult{});
  check(pkm::msg::Resume{});
  check(pkm::msg::ActiveController{});
  check(pkm::msg::Request{});
  check(pkm::msg::Reply{});
  check(pkm::msg::MotionGoal{});
  check(pkm::msg::GoalStatus{});
}

TEST(CdrJson, IdlOutsideTheSubsetSaysWhichLine) {
  try {
    IdlTypes("module m {\n  struct S {\n    wstring w;\n  };\n};\n");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "line 3: unknown type 'wstring'");
  }
  try {
    IdlTypes("module m {\n  union U switch (long) { case 1: long a; };\n};\n");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "line 2: expected module, const, typedef, enum or struct, got 'union'");
  }
}

}  // namespace
