// Sample builders and field-by-field comparison for the generated pkm::msg types.
//
// make_*(seed) sets EVERY field to a value derived from the seed, distinct for distinct seeds
// and never the default-constructed value. compare(a, b, diff) checks every field of a type
// and records the names that differ. Tests use both directions:
//   * compare(in, roundtripped) must report no difference,
//   * compare(make(1), make(2)) must report every field as different -- which proves that each
//     field comparison can fail (and that a field left out of (de)serialization would be seen).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <pkm/msg/pkm_msgs.h>

namespace pkm_test {

struct Diff {
  int checked = 0;
  std::vector<std::string> differing;

  template <class T>
  void check(const char* field, const T& a, const T& b) {
    ++checked;
    if (!(a == b)) differing.emplace_back(field);
  }
  std::string names() const {
    std::string s;
    for (const auto& n : differing) s += n + " ";
    return s;
  }
};

// Values: integers carry the seed in every byte so truncation or byte swaps show up; doubles
// are exactly representable so == is exact.
inline std::uint64_t u64(int seed, int field) {
  return 0x0101010101010101ULL * static_cast<std::uint64_t>(seed) +
         static_cast<std::uint64_t>(field);
}
inline std::int64_t i64(int seed, int field) {
  return -static_cast<std::int64_t>(u64(seed, field) >> 1);
}
inline double dbl(int seed, int field, int i = 0) {
  return 100.0 * seed + field + 0.125 * i;
}

template <std::size_t N>
inline std::array<double, N> arr(int seed, int field) {
  std::array<double, N> a{};
  for (std::size_t i = 0; i < N; ++i)
    a[i] = dbl(seed, field, static_cast<int>(i)) * (i % 2 ? -1.0 : 1.0);
  return a;
}

// A string of exactly `len` characters that depends on the seed (len = the bound tests the
// largest legal value).
inline std::string str(int seed, const char* tag, std::size_t len) {
  std::string s = std::string(tag) + "-" + std::to_string(seed) + "-";
  while (s.size() < len) s += static_cast<char>('a' + (s.size() * 7 + seed) % 26);
  return s.substr(0, len);
}

// Pick a non-default enumerator that differs between seed 1 and seed 2.
template <class E>
inline E pick(int seed, int last) {
  return static_cast<E>(last - (seed % 2));
}

using namespace pkm::msg;

inline JointState make_joint_state(int s) {
  JointState m;
  m.seq(u64(s, 1));
  m.stamp_ns(i64(s, 2));
  m.sim_time_s(dbl(s, 3));
  m.robot_id(u64(s, 4));
  m.actuator_count(static_cast<uint16_t>(s + 4));
  m.pose_count(static_cast<uint16_t>(s + 2));
  m.flags(STATE_FLAG_TORQUE_ON | (s % 2 ? STATE_FLAG_SIMULATED : STATE_FLAG_COMMAND_HELD));
  m.q(arr<MAX_ACTUATORS>(s, 8));
  m.qdot(arr<MAX_ACTUATORS>(s, 9));
  m.x(arr<MAX_POSE>(s, 10));
  m.applied(arr<MAX_ACTUATORS>(s, 11));
  return m;
}
inline void compare(const JointState& a, const JointState& b, Diff& d) {
  d.check("seq", a.seq(), b.seq());
  d.check("stamp_ns", a.stamp_ns(), b.stamp_ns());
  d.check("sim_time_s", a.sim_time_s(), b.sim_time_s());
  d.check("robot_id", a.robot_id(), b.robot_id());
  d.check("actuator_count", a.actuator_count(), b.actuator_count());
  d.check("pose_count", a.pose_count(), b.pose_count());
  d.check("flags", a.flags(), b.flags());
  d.check("q", a.q(), b.q());
  d.check("qdot", a.qdot(), b.qdot());
  d.check("x", a.x(), b.x());
  d.check("applied", a.applied(), b.applied());
}
constexpr int kJointStateFields = 11;

inline Setpoint make_setpoint(int s) {
  Setpoint m;
  m.index(u64(s, 1));
  m.time_s(dbl(s, 2));
  m.robot_id(u64(s, 3));
  m.actuator_count(static_cast<uint16_t>(s + 3));
  m.pose_count(static_cast<uint16_t>(s + 1));
  m.flags(s % 2 ? SETPOINT_FLAG_LAST : 0x80000000u);
  m.qd(arr<MAX_ACTUATORS>(s, 7));
  m.qd_dot(arr<MAX_ACTUATORS>(s, 8));
  m.qd_ddot(arr<MAX_ACTUATORS>(s, 9));
  m.xd(arr<MAX_POSE>(s, 10));
  m.xd_dot(arr<MAX_POSE>(s, 11));
  m.xd_ddot(arr<MAX_POSE>(s, 12));
  m.segment(static_cast<uint32_t>(u64(s, 13)));
  return m;
}
inline void compare(const Setpoint& a, const Setpoint& b, Diff& d) {
  d.check("index", a.index(), b.index());
  d.check("time_s", a.time_s(), b.time_s());
  d.check("robot_id", a.robot_id(), b.robot_id());
  d.check("actuator_count", a.actuator_count(), b.actuator_count());
  d.check("pose_count", a.pose_count(), b.pose_count());
  d.check("flags", a.flags(), b.flags());
  d.check("qd", a.qd(), b.qd());
  d.check("qd_dot", a.qd_dot(), b.qd_dot());
  d.check("qd_ddot", a.qd_ddot(), b.qd_ddot());
  d.check("xd", a.xd(), b.xd());
  d.check("xd_dot", a.xd_dot(), b.xd_dot());
  d.check("xd_ddot", a.xd_ddot(), b.xd_ddot());
  d.check("segment", a.segment(), b.segment());
}
constexpr int kSetpointFields = 13;

// Consecutive setpoints of distinct seeds (s + 2i: every member differs between batch seeds).
inline SetpointBatch make_setpoint_batch(int s) {
  SetpointBatch m;
  m.robot_id(u64(s, 1));
  m.count(static_cast<uint32_t>(s + 2));
  m.reserved(static_cast<uint32_t>(u64(s, 3)));
  for (int i = 0; i < MAX_SETPOINT_BATCH; ++i) m.samples()[i] = make_setpoint(s + 2 * i);
  return m;
}
inline void compare(const SetpointBatch& a, const SetpointBatch& b, Diff& d) {
  d.check("robot_id", a.robot_id(), b.robot_id());
  d.check("count", a.count(), b.count());
  d.check("reserved", a.reserved(), b.reserved());
  d.check("samples", a.samples(), b.samples());
}
constexpr int kSetpointBatchFields = 4;

inline Effort make_effort(int s) {
  Effort m;
  m.controller_id(str(s, "ctrl", 32));  // at the bound
  m.seq(u64(s, 2));
  m.state_stamp_ns(i64(s, 3));
  m.stamp_ns(i64(s, 4));
  m.compute_ns(i64(s, 5));
  m.robot_id(u64(s, 11));
  m.actuator_count(static_cast<uint16_t>(s + 4));
  m.estimate_count(static_cast<uint16_t>(s + 14));
  m.ready(s % 2 == 1);
  m.tau(arr<MAX_ACTUATORS>(s, 9));
  m.estimates(arr<MAX_ESTIMATES>(s, 10));
  m.segment(static_cast<uint32_t>(u64(s, 12)));
  m.kp(arr<MAX_ACTUATORS>(s, 13));
  m.kd(arr<MAX_ACTUATORS>(s, 14));
  m.qd_dot(arr<MAX_ACTUATORS>(s, 15));
  m.qd_ddot(arr<MAX_ACTUATORS>(s, 16));
  m.horizon_s(dbl(s, 17));
  m.qd_delta_h(arr<MAX_ACTUATORS>(s, 18));
  m.qd_dot_h(arr<MAX_ACTUATORS>(s, 19));
  m.qd_ddot_h(arr<MAX_ACTUATORS>(s, 20));
  return m;
}
inline void compare(const Effort& a, const Effort& b, Diff& d) {
  d.check("controller_id", a.controller_id(), b.controller_id());
  d.check("seq", a.seq(), b.seq());
  d.check("state_stamp_ns", a.state_stamp_ns(), b.state_stamp_ns());
  d.check("stamp_ns", a.stamp_ns(), b.stamp_ns());
  d.check("compute_ns", a.compute_ns(), b.compute_ns());
  d.check("robot_id", a.robot_id(), b.robot_id());
  d.check("actuator_count", a.actuator_count(), b.actuator_count());
  d.check("estimate_count", a.estimate_count(), b.estimate_count());
  d.check("ready", a.ready(), b.ready());
  d.check("tau", a.tau(), b.tau());
  d.check("estimates", a.estimates(), b.estimates());
  d.check("segment", a.segment(), b.segment());
  d.check("kp", a.kp(), b.kp());
  d.check("kd", a.kd(), b.kd());
  d.check("qd_dot", a.qd_dot(), b.qd_dot());
  d.check("qd_ddot", a.qd_ddot(), b.qd_ddot());
  d.check("horizon_s", a.horizon_s(), b.horizon_s());
  d.check("qd_delta_h", a.qd_delta_h(), b.qd_delta_h());
  d.check("qd_dot_h", a.qd_dot_h(), b.qd_dot_h());
  d.check("qd_ddot_h", a.qd_ddot_h(), b.qd_ddot_h());
}
constexpr int kEffortFields = 20;

inline Command make_command(int s) {
  Command m;
  m.seq(u64(s, 1));
  m.state_stamp_ns(i64(s, 2));
  m.supervisor_stamp_ns(i64(s, 3));
  m.robot_id(u64(s, 4));
  m.mode(pick<CommandMode>(s, MODE_TORQUE_OFF));
  m.actuator_count(static_cast<uint16_t>(s + 4));
  m.control(static_cast<uint16_t>(0xA5A0 + s));  // any value round-trips
  m.tau(arr<MAX_ACTUATORS>(s, 8));
  m.q_at(arr<MAX_ACTUATORS>(s, 9));
  m.qdot_at(arr<MAX_ACTUATORS>(s, 10));
  m.qd_dot(arr<MAX_ACTUATORS>(s, 11));
  m.qd_ddot(arr<MAX_ACTUATORS>(s, 12));
  m.kp(arr<MAX_ACTUATORS>(s, 13));
  m.kd(arr<MAX_ACTUATORS>(s, 14));
  m.tau_min(arr<MAX_ACTUATORS>(s, 15));
  m.tau_max(arr<MAX_ACTUATORS>(s, 16));
  m.horizon_s(dbl(s, 17));
  m.qd_delta_h(arr<MAX_ACTUATORS>(s, 18));
  m.qd_dot_h(arr<MAX_ACTUATORS>(s, 19));
  m.qd_ddot_h(arr<MAX_ACTUATORS>(s, 20));
  return m;
}
inline void compare(const Command& a, const Command& b, Diff& d) {
  d.check("seq", a.seq(), b.seq());
  d.check("state_stamp_ns", a.state_stamp_ns(), b.state_stamp_ns());
  d.check("supervisor_stamp_ns", a.supervisor_stamp_ns(), b.supervisor_stamp_ns());
  d.check("robot_id", a.robot_id(), b.robot_id());
  d.check("mode", a.mode(), b.mode());
  d.check("actuator_count", a.actuator_count(), b.actuator_count());
  d.check("control", a.control(), b.control());
  d.check("tau", a.tau(), b.tau());
  d.check("q_at", a.q_at(), b.q_at());
  d.check("qdot_at", a.qdot_at(), b.qdot_at());
  d.check("qd_dot", a.qd_dot(), b.qd_dot());
  d.check("qd_ddot", a.qd_ddot(), b.qd_ddot());
  d.check("kp", a.kp(), b.kp());
  d.check("kd", a.kd(), b.kd());
  d.check("tau_min", a.tau_min(), b.tau_min());
  d.check("tau_max", a.tau_max(), b.tau_max());
  d.check("horizon_s", a.horizon_s(), b.horizon_s());
  d.check("qd_delta_h", a.qd_delta_h(), b.qd_delta_h());
  d.check("qd_dot_h", a.qd_dot_h(), b.qd_dot_h());
  d.check("qd_ddot_h", a.qd_ddot_h(), b.qd_ddot_h());
}
constexpr int kCommandFields = 20;

inline NodeStatus make_node_status(int s) {
  NodeStatus m;
  m.node(str(s, "node", 64));
  m.state(pick<NodeState>(s, NODE_FAULT));
  m.schema_version(MSG_SCHEMA_VERSION + static_cast<uint32_t>(s));
  m.stamp_ns(i64(s, 4));
  m.cycle(u64(s, 5));
  m.last_seq(u64(s, 6));
  m.deadline_misses(u64(s, 7));
  m.events(u64(s, 8));
  m.detail(str(s, "detail", 256));
  return m;
}
inline void compare(const NodeStatus& a, const NodeStatus& b, Diff& d) {
  d.check("node", a.node(), b.node());
  d.check("state", a.state(), b.state());
  d.check("schema_version", a.schema_version(), b.schema_version());
  d.check("stamp_ns", a.stamp_ns(), b.stamp_ns());
  d.check("cycle", a.cycle(), b.cycle());
  d.check("last_seq", a.last_seq(), b.last_seq());
  d.check("deadline_misses", a.deadline_misses(), b.deadline_misses());
  d.check("events", a.events(), b.events());
  d.check("detail", a.detail(), b.detail());
}
constexpr int kNodeStatusFields = 9;

inline Event make_event(int s) {
  Event m;
  m.node(str(s, "supervisor", 64));
  m.stamp_ns(i64(s, 2));
  m.cycle(u64(s, 3));
  m.seq(u64(s, 4));
  m.reason(pick<EventReason>(s, REASON_INTERNAL_ERROR));
  m.stop(pick<StopCategory>(s, STOP_CAT2));
  m.actuator(static_cast<int16_t>(-s));
  m.value(dbl(s, 8));
  m.limit(-dbl(s, 9));
  m.text(str(s, "text", 128));
  return m;
}
inline void compare(const Event& a, const Event& b, Diff& d) {
  d.check("node", a.node(), b.node());
  d.check("stamp_ns", a.stamp_ns(), b.stamp_ns());
  d.check("cycle", a.cycle(), b.cycle());
  d.check("seq", a.seq(), b.seq());
  d.check("reason", a.reason(), b.reason());
  d.check("stop", a.stop(), b.stop());
  d.check("actuator", a.actuator(), b.actuator());
  d.check("value", a.value(), b.value());
  d.check("limit", a.limit(), b.limit());
  d.check("text", a.text(), b.text());
}
constexpr int kEventFields = 10;

inline Rejection make_rejection(int s) {
  Rejection m;
  m.seq(u64(s, 1));
  m.state_seq(u64(s, 2));
  m.stamp_ns(i64(s, 3));
  m.effort_stamp_ns(i64(s, 4));
  m.value(dbl(s, 5));
  m.limit(-dbl(s, 6));
  m.count(u64(s, 7));
  m.reason(pick<EventReason>(s, REASON_INTERNAL_ERROR));
  m.actuator(static_cast<int16_t>(-s));
  m.controller_id(str(s, "arise", 32));
  m.check(str(s, "stale_seq", 32));
  return m;
}
inline void compare(const Rejection& a, const Rejection& b, Diff& d) {
  d.check("seq", a.seq(), b.seq());
  d.check("state_seq", a.state_seq(), b.state_seq());
  d.check("stamp_ns", a.stamp_ns(), b.stamp_ns());
  d.check("effort_stamp_ns", a.effort_stamp_ns(), b.effort_stamp_ns());
  d.check("value", a.value(), b.value());
  d.check("limit", a.limit(), b.limit());
  d.check("count", a.count(), b.count());
  d.check("reason", a.reason(), b.reason());
  d.check("actuator", a.actuator(), b.actuator());
  d.check("controller_id", a.controller_id(), b.controller_id());
  d.check("check", a.check(), b.check());
}
constexpr int kRejectionFields = 11;

inline RunResult make_run_result(int s) {
  RunResult m;
  m.robot_id(u64(s, 1));
  m.stamp_ns(i64(s, 2));
  m.samples(i64(s, 3));
  m.rmse_translation_mm(dbl(s, 4));
  m.rmse_rotation_deg(dbl(s, 5));
  m.rmse_joint(dbl(s, 6));
  m.missed_commands(i64(s, 7));
  m.clock_slips(i64(s, 8));
  m.slipped_ms(dbl(s, 9));
  m.latency_count(i64(s, 10));
  m.latency_median_us(dbl(s, 11));
  m.latency_p99_us(dbl(s, 12));
  m.latency_p999_us(dbl(s, 13));
  m.latency_max_us(dbl(s, 14));
  m.fault(s % 2 == 1);
  return m;
}
inline void compare(const RunResult& a, const RunResult& b, Diff& d) {
  d.check("robot_id", a.robot_id(), b.robot_id());
  d.check("stamp_ns", a.stamp_ns(), b.stamp_ns());
  d.check("samples", a.samples(), b.samples());
  d.check("rmse_translation_mm", a.rmse_translation_mm(), b.rmse_translation_mm());
  d.check("rmse_rotation_deg", a.rmse_rotation_deg(), b.rmse_rotation_deg());
  d.check("rmse_joint", a.rmse_joint(), b.rmse_joint());
  d.check("missed_commands", a.missed_commands(), b.missed_commands());
  d.check("clock_slips", a.clock_slips(), b.clock_slips());
  d.check("slipped_ms", a.slipped_ms(), b.slipped_ms());
  d.check("latency_count", a.latency_count(), b.latency_count());
  d.check("latency_median_us", a.latency_median_us(), b.latency_median_us());
  d.check("latency_p99_us", a.latency_p99_us(), b.latency_p99_us());
  d.check("latency_p999_us", a.latency_p999_us(), b.latency_p999_us());
  d.check("latency_max_us", a.latency_max_us(), b.latency_max_us());
  d.check("fault", a.fault(), b.fault());
}
constexpr int kRunResultFields = 15;

inline Resume make_resume(int s) {
  Resume m;
  m.robot_id(u64(s, 1));
  m.segment(static_cast<uint32_t>(u64(s, 2)));
  m.pause_seq(u64(s, 3));
  m.resume_seq(u64(s, 4));
  m.reentry_cycles(u64(s, 5));
  m.pose_count(static_cast<uint16_t>(s + 2));
  m.x_from(arr<MAX_POSE>(s, 7));
  return m;
}
inline void compare(const Resume& a, const Resume& b, Diff& d) {
  d.check("robot_id", a.robot_id(), b.robot_id());
  d.check("segment", a.segment(), b.segment());
  d.check("pause_seq", a.pause_seq(), b.pause_seq());
  d.check("resume_seq", a.resume_seq(), b.resume_seq());
  d.check("reentry_cycles", a.reentry_cycles(), b.reentry_cycles());
  d.check("pose_count", a.pose_count(), b.pose_count());
  d.check("x_from", a.x_from(), b.x_from());
}
constexpr int kResumeFields = 7;

inline ActiveController make_active_controller(int s) {
  ActiveController m;
  m.robot_id(u64(s, 1));
  m.seq(u64(s, 2));
  m.reason(pick<EventReason>(s, REASON_INTERNAL_ERROR));
  m.controller_id(str(s, "standby", 32));
  return m;
}
inline void compare(const ActiveController& a, const ActiveController& b, Diff& d) {
  d.check("robot_id", a.robot_id(), b.robot_id());
  d.check("seq", a.seq(), b.seq());
  d.check("reason", a.reason(), b.reason());
  d.check("controller_id", a.controller_id(), b.controller_id());
}
constexpr int kActiveControllerFields = 4;

inline Request make_request(int s) {
  Request m;
  m.request_id(u64(s, 1));
  m.client(str(s, "pkmctl", 64));
  m.target(str(s, "ctrl", 64));
  m.verb(pick<RequestVerb>(s, VERB_SET_PARAMETER));
  m.argument(str(s, "kp=", 256));
  m.at_seq(u64(s, 6));
  return m;
}
inline void compare(const Request& a, const Request& b, Diff& d) {
  d.check("request_id", a.request_id(), b.request_id());
  d.check("client", a.client(), b.client());
  d.check("target", a.target(), b.target());
  d.check("verb", a.verb(), b.verb());
  d.check("argument", a.argument(), b.argument());
  d.check("at_seq", a.at_seq(), b.at_seq());
}
constexpr int kRequestFields = 6;

inline Reply make_reply(int s) {
  Reply m;
  m.request_id(u64(s, 1));
  m.client(str(s, "pkmctl", 64));
  m.node(str(s, "supervisor", 64));
  m.stamp_ns(i64(s, 4));
  m.ok(s % 2 == 1);
  m.message(str(s, "done", 256));
  return m;
}
inline void compare(const Reply& a, const Reply& b, Diff& d) {
  d.check("request_id", a.request_id(), b.request_id());
  d.check("client", a.client(), b.client());
  d.check("node", a.node(), b.node());
  d.check("stamp_ns", a.stamp_ns(), b.stamp_ns());
  d.check("ok", a.ok(), b.ok());
  d.check("message", a.message(), b.message());
}
constexpr int kReplyFields = 6;

inline GoalPoint make_goal_point(int s) {
  GoalPoint m;
  m.offset(arr<MAX_POSE>(s, 1));
  m.duration_s(dbl(s, 2));
  m.max_velocity(dbl(s, 3));
  m.max_acceleration(dbl(s, 4));
  m.max_jerk(dbl(s, 5));
  m.max_angular_velocity(dbl(s, 6));
  m.max_angular_acceleration(dbl(s, 7));
  m.max_angular_jerk(dbl(s, 8));
  m.joints(arr<MAX_ACTUATORS>(s, 9));
  return m;
}

inline MotionGoal make_motion_goal(int s) {
  MotionGoal m;
  m.robot_id(u64(s, 1));
  m.goal_id(u64(s, 2));
  m.replace_at_seq(u64(s, 3));
  m.client(str(s, "app", 64));
  m.kind(pick<GoalKind>(s, GOAL_CANCEL));
  m.space(pick<GoalSpace>(s + 1, GOAL_JOINT_SPACE));
  m.count(static_cast<uint32_t>(s + 3));
  for (int i = 0; i < MAX_GOAL_POINTS; ++i) m.points()[i] = make_goal_point(s + 2 * i);
  return m;
}
inline void compare(const MotionGoal& a, const MotionGoal& b, Diff& d) {
  d.check("robot_id", a.robot_id(), b.robot_id());
  d.check("goal_id", a.goal_id(), b.goal_id());
  d.check("replace_at_seq", a.replace_at_seq(), b.replace_at_seq());
  d.check("client", a.client(), b.client());
  d.check("kind", a.kind(), b.kind());
  d.check("space", a.space(), b.space());
  d.check("count", a.count(), b.count());
  d.check("points", a.points(), b.points());
}
constexpr int kMotionGoalFields = 8;

inline GoalStatus make_goal_status(int s) {
  GoalStatus m;
  m.robot_id(u64(s, 1));
  m.goal_id(u64(s, 2));
  m.start_seq(u64(s, 3));
  m.end_seq(u64(s, 4));
  m.stamp_ns(i64(s, 5));
  m.fraction(dbl(s, 6));
  m.state(pick<GoalState>(s, GOAL_ABORTED));
  m.client(str(s, "app", 64));
  m.reason(str(s, "unreachable", 256));
  return m;
}
inline void compare(const GoalStatus& a, const GoalStatus& b, Diff& d) {
  d.check("robot_id", a.robot_id(), b.robot_id());
  d.check("goal_id", a.goal_id(), b.goal_id());
  d.check("start_seq", a.start_seq(), b.start_seq());
  d.check("end_seq", a.end_seq(), b.end_seq());
  d.check("stamp_ns", a.stamp_ns(), b.stamp_ns());
  d.check("fraction", a.fraction(), b.fraction());
  d.check("state", a.state(), b.state());
  d.check("client", a.client(), b.client());
  d.check("reason", a.reason(), b.reason());
}
constexpr int kGoalStatusFields = 9;

}  // namespace pkm_test
