// Tests of the Fast DDS type support generated from idl/pkm_msgs.idl (target pkm_msgs).
// No DDS entity is created: only the generated PubSubTypes (CDR), so no network traffic.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>

#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <fastrtps/utils/md5.h>
#include <pkm/msg/pkm_msgsPubSubTypes.h>

#include "msgs_samples.h"

namespace {

using eprosima::fastrtps::rtps::InstanceHandle_t;
using eprosima::fastrtps::rtps::SerializedPayload_t;
using namespace pkm::msg;
using pkm_test::Diff;

// Bound on the wire size of one JointState sample (the hottest topic: one per plant cycle),
// encapsulation header included. The type is fixed-size (220 bytes today, with the drives'
// applied efforts); the bound leaves room for four more 8-byte fields before anyone has to think
// again. At 10 kHz: < 2.6 MB/s.
constexpr std::uint32_t kJointStateWireBound = 256;

// The 4-byte CDR encapsulation header (representation id + options) before the data.
constexpr std::uint32_t kEncapsulation = 4;

template <class PubSub, class T>
SerializedPayload_t serialize(const T& in) {
  PubSub type;
  SerializedPayload_t payload(type.m_typeSize);
  T copy = in;  // the TopicDataType API takes void*
  EXPECT_TRUE(type.serialize(&copy, &payload));
  EXPECT_GT(payload.length, kEncapsulation);
  EXPECT_LE(payload.length, type.m_typeSize);
  EXPECT_EQ(payload.length, type.getSerializedSizeProvider(&copy)());
  return payload;
}

// Serialize `in`, deserialize into an object pre-filled with `poison` (every field different),
// then compare every field: a field that is not (de)serialized keeps its poison value.
template <class PubSub, class T>
void expect_round_trip(const T& in, const T& poison) {
  SerializedPayload_t payload = serialize<PubSub>(in);
  PubSub type;
  T out = poison;
  ASSERT_TRUE(type.deserialize(&payload, &out));
  Diff d;
  pkm_test::compare(in, out, d);
  EXPECT_TRUE(d.differing.empty()) << "fields lost in the round trip: " << d.names();
  EXPECT_TRUE(in == out);  // the generated operator== agrees
}

// make(1) and make(2) must differ in every field, else a comparison could not fail.
template <class T>
void expect_all_fields_differ(const T& a, const T& b, int fields_in_idl) {
  Diff d;
  pkm_test::compare(a, b, d);
  EXPECT_EQ(d.checked, fields_in_idl) << "compare() does not check every IDL field";
  EXPECT_EQ(static_cast<int>(d.differing.size()), d.checked)
      << "samples of different seeds must differ in every field; differing: " << d.names();
}

#define PKM_ROUND_TRIP_TEST(Type, make, nfields)                                   \
  TEST(MsgsRoundTrip, Type) {                                                      \
    const Type a = pkm_test::make(1);                                              \
    const Type b = pkm_test::make(2);                                              \
    expect_all_fields_differ(a, b, nfields);                                       \
    expect_round_trip<Type##PubSubType>(a, b);                                     \
    expect_round_trip<Type##PubSubType>(b, a);                                     \
    expect_round_trip<Type##PubSubType>(Type{}, a); /* defaults (zeros, "") too */ \
  }

PKM_ROUND_TRIP_TEST(JointState, make_joint_state, pkm_test::kJointStateFields)
PKM_ROUND_TRIP_TEST(Setpoint, make_setpoint, pkm_test::kSetpointFields)
PKM_ROUND_TRIP_TEST(SetpointBatch, make_setpoint_batch, pkm_test::kSetpointBatchFields)
PKM_ROUND_TRIP_TEST(Effort, make_effort, pkm_test::kEffortFields)
PKM_ROUND_TRIP_TEST(Command, make_command, pkm_test::kCommandFields)
PKM_ROUND_TRIP_TEST(NodeStatus, make_node_status, pkm_test::kNodeStatusFields)
PKM_ROUND_TRIP_TEST(Event, make_event, pkm_test::kEventFields)
PKM_ROUND_TRIP_TEST(Rejection, make_rejection, pkm_test::kRejectionFields)
PKM_ROUND_TRIP_TEST(RunResult, make_run_result, pkm_test::kRunResultFields)
PKM_ROUND_TRIP_TEST(Resume, make_resume, pkm_test::kResumeFields)
PKM_ROUND_TRIP_TEST(ActiveController, make_active_controller, pkm_test::kActiveControllerFields)
PKM_ROUND_TRIP_TEST(Request, make_request, pkm_test::kRequestFields)
PKM_ROUND_TRIP_TEST(Reply, make_reply, pkm_test::kReplyFields)
PKM_ROUND_TRIP_TEST(MotionGoal, make_motion_goal, pkm_test::kMotionGoalFields)
PKM_ROUND_TRIP_TEST(GoalStatus, make_goal_status, pkm_test::kGoalStatusFields)

TEST(MsgsTypeNames, RegisteredNamesAreModuleScoped) {
  // Same names as Cyclone's idlc descriptors; -typeros2 would give "pkm::msg::dds_::X_".
  EXPECT_STREQ(JointStatePubSubType().getName(), "pkm::msg::JointState");
  EXPECT_STREQ(SetpointPubSubType().getName(), "pkm::msg::Setpoint");
  EXPECT_STREQ(SetpointBatchPubSubType().getName(), "pkm::msg::SetpointBatch");
  EXPECT_STREQ(EffortPubSubType().getName(), "pkm::msg::Effort");
  EXPECT_STREQ(CommandPubSubType().getName(), "pkm::msg::Command");
  EXPECT_STREQ(NodeStatusPubSubType().getName(), "pkm::msg::NodeStatus");
  EXPECT_STREQ(EventPubSubType().getName(), "pkm::msg::Event");
  EXPECT_STREQ(RejectionPubSubType().getName(), "pkm::msg::Rejection");
  EXPECT_STREQ(RunResultPubSubType().getName(), "pkm::msg::RunResult");
  EXPECT_STREQ(ResumePubSubType().getName(), "pkm::msg::Resume");
  EXPECT_STREQ(ActiveControllerPubSubType().getName(), "pkm::msg::ActiveController");
  EXPECT_STREQ(RequestPubSubType().getName(), "pkm::msg::Request");
  EXPECT_STREQ(ReplyPubSubType().getName(), "pkm::msg::Reply");
}

InstanceHandle_t key_of(EffortPubSubType& type, const Effort& e) {
  InstanceHandle_t h;
  Effort copy = e;
  EXPECT_TRUE(type.getKey(&copy, &h));
  EXPECT_TRUE(h.isDefined());
  return h;
}

TEST(MsgsKeys, EffortInstanceIsTheControllerId) {
  EffortPubSubType type;
  ASSERT_TRUE(type.m_isGetKeyDefined);

  Effort ctc = pkm_test::make_effort(1);
  ctc.controller_id("ctc");
  Effort pid = ctc;  // identical but for the id
  pid.controller_id("pid");
  Effort ctc_later = pkm_test::make_effort(2);  // every other field different
  ctc_later.controller_id("ctc");

  const InstanceHandle_t h_ctc = key_of(type, ctc);
  const InstanceHandle_t h_pid = key_of(type, pid);
  const InstanceHandle_t h_ctc_later = key_of(type, ctc_later);
  EXPECT_NE(h_ctc, h_pid) << "different controller ids must be different instances";
  EXPECT_EQ(h_ctc, h_ctc_later) << "the instance must depend on controller_id only";

  // The key max size (4 + 32 + 1) exceeds 16 bytes, so the handle is the MD5 of the
  // big-endian CDR key (u32 length incl. NUL, chars, NUL) -- the DDS-standard key hash.
  const unsigned char key_be[] = {0, 0, 0, 4, 'c', 't', 'c', 0};
  MD5 md5;
  md5.update(key_be, sizeof key_be);
  md5.finalize();
  InstanceHandle_t expected;
  for (int i = 0; i < 16; ++i) expected.value[i] = md5.digest[i];
  EXPECT_EQ(h_ctc, expected);
}

TEST(MsgsKeys, ControllerIdsAreSignificantInTheirFirst32CharsOnly) {
  // fixed_string<32> truncates silently on assignment (and on deserialization of a longer
  // string from a non-conforming writer): ids must be unique within 32 characters.
  EffortPubSubType type;
  Effort a, b;
  a.controller_id(std::string(32, 'x') + "-a");
  b.controller_id(std::string(32, 'x') + "-b");
  EXPECT_EQ(a.controller_id().size(), 32u);
  EXPECT_EQ(key_of(type, a), key_of(type, b));
}

TEST(MsgsKeys, NodeStatusInstanceIsTheNodeName) {
  NodeStatusPubSubType type;
  ASSERT_TRUE(type.m_isGetKeyDefined);
  NodeStatus sup = pkm_test::make_node_status(1), ctl = sup, sup2 = pkm_test::make_node_status(2);
  sup.node("supervisor");
  ctl.node("ctrl.ctc");
  sup2.node("supervisor");
  InstanceHandle_t h1, h2, h3;
  ASSERT_TRUE(type.getKey(&sup, &h1));
  ASSERT_TRUE(type.getKey(&ctl, &h2));
  ASSERT_TRUE(type.getKey(&sup2, &h3));
  EXPECT_NE(h1, h2);
  EXPECT_EQ(h1, h3);
}

TEST(MsgsKeys, StreamTopicsAreUnkeyed) {
  // One instance per topic: adding @key to these would change history/QoS semantics.
  EXPECT_FALSE(JointStatePubSubType().m_isGetKeyDefined);
  EXPECT_FALSE(SetpointBatchPubSubType().m_isGetKeyDefined);
  EXPECT_FALSE(CommandPubSubType().m_isGetKeyDefined);
  EXPECT_FALSE(EventPubSubType().m_isGetKeyDefined);
  EXPECT_FALSE(RejectionPubSubType().m_isGetKeyDefined);
  EXPECT_FALSE(RunResultPubSubType().m_isGetKeyDefined);
  EXPECT_FALSE(ResumePubSubType().m_isGetKeyDefined);
  EXPECT_FALSE(ActiveControllerPubSubType().m_isGetKeyDefined);
  EXPECT_FALSE(RequestPubSubType().m_isGetKeyDefined);
  EXPECT_FALSE(ReplyPubSubType().m_isGetKeyDefined);
}

TEST(MsgsSize, JointStateIsFixedSizeAndUnderItsBound) {
  JointStatePubSubType type;
  SerializedPayload_t payload = serialize<JointStatePubSubType>(pkm_test::make_joint_state(1));
  RecordProperty("joint_state_wire_bytes", static_cast<int>(payload.length));
  EXPECT_LE(payload.length, kJointStateWireBound);
  EXPECT_LE(type.m_typeSize, kJointStateWireBound);
  // Fixed-size: a sample always serializes to the maximum (no sequence, no string).
  EXPECT_EQ(payload.length, kEncapsulation + JointState::getMaxCdrSerializedSize());
  // And the C++ layout has no hidden padding: it equals the CDR data.
  EXPECT_EQ(sizeof(JointState), payload.length - kEncapsulation);
}

// Every type has a finite maximum wire size and a sample of it always fits in m_typeSize.
template <class PubSub, class T>
void expect_max_size_holds(const T& sample, std::uint32_t expected_bound = 2048) {
  PubSub type;
  T copy = sample;
  const std::uint32_t max_wire =
      kEncapsulation + static_cast<std::uint32_t>(T::getMaxCdrSerializedSize());
  EXPECT_GE(type.m_typeSize, max_wire);
  EXPECT_LE(type.getSerializedSizeProvider(&copy)(), max_wire);
  EXPECT_LE(type.m_typeSize, expected_bound) << "larger than expected for " << type.getName();
}

TEST(MsgsSize, EveryTypeHasABoundedWireSize) {
  // make(1) fills every string to its bound, so these are the largest samples.
  expect_max_size_holds<JointStatePubSubType>(pkm_test::make_joint_state(1));
  expect_max_size_holds<SetpointPubSubType>(pkm_test::make_setpoint(1));
  // A batch is one UDP datagram of Fast DDS (no fragmentation below ~64 KB).
  expect_max_size_holds<SetpointBatchPubSubType>(pkm_test::make_setpoint_batch(1), 8192);
  expect_max_size_holds<EffortPubSubType>(pkm_test::make_effort(1));
  expect_max_size_holds<CommandPubSubType>(pkm_test::make_command(1));
  expect_max_size_holds<NodeStatusPubSubType>(pkm_test::make_node_status(1));
  expect_max_size_holds<EventPubSubType>(pkm_test::make_event(1));
  expect_max_size_holds<RejectionPubSubType>(pkm_test::make_rejection(1));
  expect_max_size_holds<RunResultPubSubType>(pkm_test::make_run_result(1));
  expect_max_size_holds<ResumePubSubType>(pkm_test::make_resume(1));
  expect_max_size_holds<ActiveControllerPubSubType>(pkm_test::make_active_controller(1));
  expect_max_size_holds<RequestPubSubType>(pkm_test::make_request(1));
  expect_max_size_holds<ReplyPubSubType>(pkm_test::make_reply(1));
  // 16 way-points of 17 doubles each (pose, joints, timing): a goal is written once, reliably,
  // not every cycle, so its size is no loop's concern.
  expect_max_size_holds<MotionGoalPubSubType>(pkm_test::make_motion_goal(1), 2560);
  expect_max_size_holds<GoalStatusPubSubType>(pkm_test::make_goal_status(1));
}

TEST(MsgsSize, HotTypesAreBoundedAndPlain) {
  // is_bounded(): Fast DDS allows data sharing only for bounded types. fastddsgen 2.3.0
  // (idl-parser 1.4.0) reports every struct holding an ENUM as unbounded (Command,
  // NodeStatus, Event, Request), although their size is fixed; the types below have none.
  EXPECT_TRUE(JointStatePubSubType().is_bounded());
  EXPECT_TRUE(SetpointBatchPubSubType().is_bounded());
  EXPECT_TRUE(EffortPubSubType().is_bounded());
  EXPECT_TRUE(ReplyPubSubType().is_bounded());
  // is_plain(): memory layout == wire layout, eligible for zero-copy loans between Fast DDS
  // processes. Strings (and, in 2.3.0, enums) make a type non-plain.
  EXPECT_TRUE(JointStatePubSubType().is_plain());
  EXPECT_TRUE(SetpointBatchPubSubType().is_plain());
}

TEST(MsgsRobustness, TruncatedPayloadIsRejected) {
  for (std::uint32_t cut : {1u, 8u, 100u}) {
    SerializedPayload_t p = serialize<JointStatePubSubType>(pkm_test::make_joint_state(1));
    p.length -= cut;
    JointState out;
    EXPECT_FALSE(JointStatePubSubType().deserialize(&p, &out)) << "cut " << cut;
  }
  SerializedPayload_t p = serialize<EffortPubSubType>(pkm_test::make_effort(1));
  p.length -= 8;
  Effort out;
  EXPECT_FALSE(EffortPubSubType().deserialize(&p, &out));
}

}  // namespace
