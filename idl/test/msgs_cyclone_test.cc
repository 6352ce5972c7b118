// Cross-vendor check without a network: the same IDL compiled by fastddsgen (C++, pkm_msgs)
// and by Cyclone's idlc (C, pkm_msgs_c) must give the same type names, the same keys and the
// same XCDR1 bytes. Fast DDS serializes; Cyclone validates and reads the bytes, every field is
// compared, Cyclone writes them again and the bytes must be identical; Fast DDS reads
// Cyclone's bytes back.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <pkm/msg/pkm_msgsPubSubTypes.h>

#include "cyclone_cdr.h"
#include "msgs_samples.h"
#include "pkm_msgs.h"  // Cyclone C types (idlc), pkm_msg_* in the global namespace

namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;
using namespace pkm::msg;

template <std::size_t N>
void expect_array(const char* name, const double (&c)[N], const std::array<double, N>& cpp) {
  for (std::size_t i = 0; i < N; ++i) EXPECT_EQ(c[i], cpp[i]) << name << "[" << i << "]";
}
#define EQ(f) EXPECT_EQ(c.f, cpp.f()) << #f
#define EQ_ENUM(f) EXPECT_EQ(static_cast<int>(c.f), static_cast<int>(cpp.f())) << #f
#define EQ_STR(f) EXPECT_STREQ(c.f, cpp.f().c_str()) << #f
#define EQ_ARR(f) expect_array(#f, c.f, cpp.f())

void compare_c(const pkm_msg_JointState& c, const JointState& cpp) {
  EQ(seq);
  EQ(stamp_ns);
  EQ(sim_time_s);
  EQ(robot_id);
  EQ(actuator_count);
  EQ(pose_count);
  EQ(flags);
  EQ_ARR(q);
  EQ_ARR(qdot);
  EQ_ARR(x);
  EQ_ARR(applied);
}
void compare_c(const pkm_msg_Setpoint& c, const Setpoint& cpp) {
  EQ(index);
  EQ(time_s);
  EQ(robot_id);
  EQ(actuator_count);
  EQ(pose_count);
  EQ(flags);
  EQ_ARR(qd);
  EQ_ARR(qd_dot);
  EQ_ARR(qd_ddot);
  EQ_ARR(xd);
  EQ_ARR(xd_dot);
  EQ_ARR(xd_ddot);
  EQ(segment);
}
void compare_c(const pkm_msg_SetpointBatch& c, const SetpointBatch& cpp) {
  EQ(robot_id);
  EQ(count);
  EQ(reserved);
  for (int i = 0; i < MAX_SETPOINT_BATCH; ++i) compare_c(c.samples[i], cpp.samples()[i]);
}
void compare_c(const pkm_msg_Effort& c, const Effort& cpp) {
  EQ_STR(controller_id);
  EQ(seq);
  EQ(state_stamp_ns);
  EQ(stamp_ns);
  EQ(compute_ns);
  EQ(robot_id);
  EQ(actuator_count);
  EQ(estimate_count);
  EQ(ready);
  EQ_ARR(tau);
  EQ_ARR(estimates);
  EQ(segment);
  EQ_ARR(kp);
  EQ_ARR(kd);
  EQ_ARR(qd_dot);
  EQ_ARR(qd_ddot);
  EQ(horizon_s);
  EQ_ARR(qd_delta_h);
  EQ_ARR(qd_dot_h);
  EQ_ARR(qd_ddot_h);
}
void compare_c(const pkm_msg_Command& c, const Command& cpp) {
  EQ(seq);
  EQ(state_stamp_ns);
  EQ(supervisor_stamp_ns);
  EQ(robot_id);
  EQ_ENUM(mode);
  EQ(actuator_count);
  EQ(control);
  EQ_ARR(tau);
  EQ_ARR(q_at);
  EQ_ARR(qdot_at);
  EQ_ARR(qd_dot);
  EQ_ARR(qd_ddot);
  EQ_ARR(kp);
  EQ_ARR(kd);
  EQ_ARR(tau_min);
  EQ_ARR(tau_max);
  EQ(horizon_s);
  EQ_ARR(qd_delta_h);
  EQ_ARR(qd_dot_h);
  EQ_ARR(qd_ddot_h);
}
void compare_c(const pkm_msg_NodeStatus& c, const NodeStatus& cpp) {
  EQ_STR(node);
  EQ_ENUM(state);
  EQ(schema_version);
  EQ(stamp_ns);
  EQ(cycle);
  EQ(last_seq);
  EQ(deadline_misses);
  EQ(events);
  EQ_STR(detail);
}
void compare_c(const pkm_msg_Event& c, const Event& cpp) {
  EQ_STR(node);
  EQ(stamp_ns);
  EQ(cycle);
  EQ(seq);
  EQ_ENUM(reason);
  EQ_ENUM(stop);
  EQ(actuator);
  EQ(value);
  EQ(limit);
  EQ_STR(text);
}
void compare_c(const pkm_msg_Rejection& c, const Rejection& cpp) {
  EQ(seq);
  EQ(state_seq);
  EQ(stamp_ns);
  EQ(effort_stamp_ns);
  EQ(value);
  EQ(limit);
  EQ(count);
  EQ_ENUM(reason);
  EQ(actuator);
  EQ_STR(controller_id);
  EQ_STR(check);
}
void compare_c(const pkm_msg_RunResult& c, const RunResult& cpp) {
  EQ(robot_id);
  EQ(stamp_ns);
  EQ(samples);
  EQ(rmse_translation_mm);
  EQ(rmse_rotation_deg);
  EQ(rmse_joint);
  EQ(missed_commands);
  EQ(clock_slips);
  EQ(slipped_ms);
  EQ(latency_count);
  EQ(latency_median_us);
  EQ(latency_p99_us);
  EQ(latency_p999_us);
  EQ(latency_max_us);
  EQ(fault);
}
void compare_c(const pkm_msg_Resume& c, const Resume& cpp) {
  EQ(robot_id);
  EQ(segment);
  EQ(pause_seq);
  EQ(resume_seq);
  EQ(reentry_cycles);
  EQ(pose_count);
  EQ_ARR(x_from);
}
void compare_c(const pkm_msg_ActiveController& c, const ActiveController& cpp) {
  EQ(robot_id);
  EQ(seq);
  EQ_ENUM(reason);
  EQ_STR(controller_id);
}
void compare_c(const pkm_msg_Request& c, const Request& cpp) {
  EQ(request_id);
  EQ_STR(client);
  EQ_STR(target);
  EQ_ENUM(verb);
  EQ_STR(argument);
  EQ(at_seq);
}
void compare_c(const pkm_msg_Reply& c, const Reply& cpp) {
  EQ(request_id);
  EQ_STR(client);
  EQ_STR(node);
  EQ(stamp_ns);
  EQ(ok);
  EQ_STR(message);
}
void compare_c(const pkm_msg_GoalPoint& c, const GoalPoint& cpp) {
  EQ_ARR(offset);
  EQ_ARR(joints);
  EQ(duration_s);
  EQ(max_velocity);
  EQ(max_acceleration);
  EQ(max_jerk);
  EQ(max_angular_velocity);
  EQ(max_angular_acceleration);
  EQ(max_angular_jerk);
}
void compare_c(const pkm_msg_MotionGoal& c, const MotionGoal& cpp) {
  EQ(robot_id);
  EQ(goal_id);
  EQ(replace_at_seq);
  EQ_STR(client);
  EQ_ENUM(kind);
  EQ_ENUM(space);
  EQ(count);
  for (int i = 0; i < MAX_GOAL_POINTS; ++i) compare_c(c.points[i], cpp.points()[i]);
}
void compare_c(const pkm_msg_GoalStatus& c, const GoalStatus& cpp) {
  EQ(robot_id);
  EQ(goal_id);
  EQ(start_seq);
  EQ(end_seq);
  EQ(stamp_ns);
  EQ(fraction);
  EQ_ENUM(state);
  EQ_STR(client);
  EQ_STR(reason);
}

template <class PubSub, class CType, class CppType>
void expect_wire_compatible(const CppType& in, const dds_topic_descriptor_t& desc) {
  // Fast DDS -> bytes
  PubSub type;
  SerializedPayload_t payload(type.m_typeSize);
  CppType copy = in;
  ASSERT_TRUE(type.serialize(&copy, &payload));
  ASSERT_GT(payload.length, 4u);
  // Encapsulation: CDR little endian (XCDR1, PLAIN_CDR) -- what Cyclone expects for @final.
  EXPECT_EQ(payload.data[0], 0x00);
  EXPECT_EQ(payload.data[1], 0x01);
  const std::uint32_t size = payload.length - 4;
  std::vector<char> fast_bytes(payload.data + 4, payload.data + payload.length);

  // Cyclone validates them as a reader does before accepting a sample ...
  std::uint32_t consumed = 0;
  ASSERT_TRUE(pkm_test::cyclone::normalize(fast_bytes, desc.m_ops, &consumed))
      << "Cyclone rejects Fast DDS's serialization of " << desc.m_typename;
  EXPECT_EQ(consumed, size) << "Cyclone parsed a different length";

  // ... reads them: every field as Fast DDS meant it ...
  CType c;
  std::memset(&c, 0, sizeof c);
  pkm_test::cyclone::read(fast_bytes, &c, desc.m_ops);
  compare_c(c, in);

  // ... and writes exactly the same bytes.
  const std::vector<char> cyclone_bytes = pkm_test::cyclone::write(&c, desc.m_ops);
  EXPECT_EQ(cyclone_bytes, fast_bytes) << "XCDR1 bytes differ for " << desc.m_typename;

  // Fast DDS reads Cyclone's bytes.
  SerializedPayload_t back(static_cast<std::uint32_t>(cyclone_bytes.size() + 4));
  back.data[0] = 0x00;
  back.data[1] = 0x01;
  std::memcpy(back.data + 4, cyclone_bytes.data(), cyclone_bytes.size());
  back.length = static_cast<std::uint32_t>(cyclone_bytes.size() + 4);
  CppType out;
  ASSERT_TRUE(type.deserialize(&back, &out));
  pkm_test::Diff d;
  pkm_test::compare(in, out, d);
  EXPECT_TRUE(d.differing.empty()) << d.names();

  // Same registered type name on both sides (else readers and writers never match).
  EXPECT_STREQ(desc.m_typename, type.getName());
}

#define PKM_INTEROP_TEST(Type, make)                                                 \
  TEST(MsgsCycloneInterop, Type) {                                                   \
    expect_wire_compatible<Type##PubSubType, pkm_msg_##Type>(pkm_test::make(1),      \
                                                             pkm_msg_##Type##_desc); \
    expect_wire_compatible<Type##PubSubType, pkm_msg_##Type>(pkm_test::make(2),      \
                                                             pkm_msg_##Type##_desc); \
  }

PKM_INTEROP_TEST(JointState, make_joint_state)
PKM_INTEROP_TEST(Setpoint, make_setpoint)
PKM_INTEROP_TEST(SetpointBatch, make_setpoint_batch)
PKM_INTEROP_TEST(Effort, make_effort)
PKM_INTEROP_TEST(Command, make_command)
PKM_INTEROP_TEST(NodeStatus, make_node_status)
PKM_INTEROP_TEST(Event, make_event)
PKM_INTEROP_TEST(Rejection, make_rejection)
PKM_INTEROP_TEST(RunResult, make_run_result)
PKM_INTEROP_TEST(Resume, make_resume)
PKM_INTEROP_TEST(ActiveController, make_active_controller)
PKM_INTEROP_TEST(Request, make_request)
PKM_INTEROP_TEST(Reply, make_reply)
PKM_INTEROP_TEST(MotionGoal, make_motion_goal)
PKM_INTEROP_TEST(GoalStatus, make_goal_status)

TEST(MsgsCycloneInterop, KeysAgree) {
  ASSERT_EQ(pkm_msg_Effort_desc.m_nkeys, 1u);
  EXPECT_STREQ(pkm_msg_Effort_desc.m_keys[0].m_name, "controller_id");
  ASSERT_EQ(pkm_msg_NodeStatus_desc.m_nkeys, 1u);
  EXPECT_STREQ(pkm_msg_NodeStatus_desc.m_keys[0].m_name, "node");
  for (const dds_topic_descriptor_t* d :
       {&pkm_msg_JointState_desc, &pkm_msg_SetpointBatch_desc, &pkm_msg_Command_desc,
        &pkm_msg_Event_desc, &pkm_msg_Rejection_desc, &pkm_msg_RunResult_desc, &pkm_msg_Resume_desc,
        &pkm_msg_ActiveController_desc, &pkm_msg_Request_desc, &pkm_msg_Reply_desc}) {
    EXPECT_EQ(d->m_nkeys, 0u) << d->m_typename;
  }
}

TEST(MsgsCycloneInterop, ConstantsAgree) {
  EXPECT_EQ(pkm_msg_MAX_ACTUATORS, MAX_ACTUATORS);
  EXPECT_EQ(pkm_msg_MAX_POSE, MAX_POSE);
  EXPECT_EQ(pkm_msg_MAX_ESTIMATES, MAX_ESTIMATES);
  EXPECT_EQ(pkm_msg_MAX_SETPOINT_BATCH, MAX_SETPOINT_BATCH);
  EXPECT_EQ(pkm_msg_MSG_SCHEMA_VERSION, MSG_SCHEMA_VERSION);
  EXPECT_EQ(static_cast<int>(pkm_msg_MODE_TORQUE_OFF), static_cast<int>(MODE_TORQUE_OFF));
  EXPECT_EQ(static_cast<int>(pkm_msg_REASON_INTERNAL_ERROR),
            static_cast<int>(REASON_INTERNAL_ERROR));
  EXPECT_EQ(static_cast<int>(pkm_msg_VERB_SET_PARAMETER), static_cast<int>(VERB_SET_PARAMETER));
}

}  // namespace
