#include "pkm/runtime/message_traits.h"

#include <algorithm>

#include <cstring>
#include <type_traits>

#include <pkm/msg/pkm_msgsPubSubTypes.h>

#include "pkm_msgs.h"  // idlc: C types of idl/pkm_msgs.idl (pkm_msgs_c), pkm_msg_* globals

namespace pkm::runtime {
namespace {

// --- pkm::msg (fastddsgen) <-> idlc's C structs, one member at a time -------------------------
// Scalars, booleans and enums (the IDL's enums have the same enumerators in the same order).
template <class D, class S>
void copy_member(D& d, const S& s) {
  d = static_cast<D>(s);
}
template <class T, std::size_t N>
void copy_member(T (&d)[N], const std::array<T, N>& s) {
  std::copy(s.begin(), s.end(), d);
}
template <class T, std::size_t N>
void copy_member(std::array<T, N>& d, const T (&s)[N]) {
  std::copy(s, s + N, d.begin());
}
template <class Msg>
struct Cyclone;  // the C type and descriptor of Msg, and the copies member by member
// Arrays of structs (SetpointBatch.samples): element by element through the struct's copies.
template <class C, class Msg, std::size_t N>
requires std::is_class_v<Msg>
void copy_member(C (&d)[N], const std::array<Msg, N>& s) {
  for (std::size_t i = 0; i < N; ++i) Cyclone<Msg>::to(s[i], d[i]);
}
template <class Msg, class C, std::size_t N>
requires std::is_class_v<Msg>
void copy_member(std::array<Msg, N>& d, const C (&s)[N]) {
  for (std::size_t i = 0; i < N; ++i) Cyclone<Msg>::from(s[i], d[i]);
}
template <std::size_t N>
void copy_member(char (&d)[N + 1], const eprosima::fastrtps::fixed_string<N>& s) {
  const std::size_t n = std::min<std::size_t>(s.size(), N);
  std::memcpy(d, s.c_str(), n);
  d[n] = '\0';
}
template <std::size_t N>
void copy_member(eprosima::fastrtps::fixed_string<N>& d, const char (&s)[N + 1]) {
  d = s;  // stops at the NUL; a C string is at most N chars
}

// The members of each struct, in IDL order (a member missing here would be zero on Cyclone:
// the runtime test checks every type's round trip member by member).
// (clang-format does not settle on one layout for these lists)
// clang-format off
#define PKM_MEMBERS_JointState(M) \
  M(seq) M(stamp_ns) M(sim_time_s) M(robot_id) M(actuator_count) M(pose_count) M(flags) M(q) \
  M(qdot) M(x) M(applied)
#define PKM_MEMBERS_Setpoint(M) \
  M(index) M(time_s) M(robot_id) M(actuator_count) M(pose_count) M(flags) M(qd) M(qd_dot) \
  M(qd_ddot) M(xd) M(xd_dot) M(xd_ddot) M(segment)
#define PKM_MEMBERS_SetpointBatch(M) M(robot_id) M(count) M(reserved) M(samples)
#define PKM_MEMBERS_Effort(M) \
  M(controller_id) M(seq) M(state_stamp_ns) M(stamp_ns) M(compute_ns) M(robot_id) \
  M(actuator_count) M(estimate_count) M(ready) M(tau) M(estimates) M(segment) M(kp) M(kd) \
  M(qd_dot) M(qd_ddot) M(horizon_s) M(qd_delta_h) M(qd_dot_h) M(qd_ddot_h)
#define PKM_MEMBERS_Command(M) \
  M(seq) M(state_stamp_ns) M(supervisor_stamp_ns) M(robot_id) M(mode) M(actuator_count) \
  M(control) M(tau) M(q_at) M(qdot_at) M(qd_dot) M(qd_ddot) M(kp) M(kd) M(tau_min) M(tau_max) \
  M(horizon_s) M(qd_delta_h) M(qd_dot_h) M(qd_ddot_h)
#define PKM_MEMBERS_NodeStatus(M) \
  M(node) M(state) M(schema_version) M(stamp_ns) M(cycle) M(last_seq) M(deadline_misses) \
  M(events) M(detail)
#define PKM_MEMBERS_Event(M) \
  M(node) M(stamp_ns) M(cycle) M(seq) M(reason) M(stop) M(actuator) M(value) M(limit) M(text)
#define PKM_MEMBERS_Rejection(M) \
  M(seq) M(state_seq) M(stamp_ns) M(effort_stamp_ns) M(value) M(limit) M(count) M(reason) \
  M(actuator) M(controller_id) M(check)
#define PKM_MEMBERS_RunResult(M) \
  M(robot_id) M(stamp_ns) M(samples) M(rmse_translation_mm) M(rmse_rotation_deg) M(rmse_joint) \
  M(missed_commands) M(clock_slips) M(slipped_ms) M(latency_count) M(latency_median_us) \
  M(latency_p99_us) M(latency_p999_us) M(latency_max_us) M(fault)
#define PKM_MEMBERS_Resume(M) \
  M(robot_id) M(segment) M(pause_seq) M(resume_seq) M(reentry_cycles) M(pose_count) M(x_from)
#define PKM_MEMBERS_ActiveController(M) M(robot_id) M(seq) M(reason) M(controller_id)
#define PKM_MEMBERS_Request(M) M(request_id) M(client) M(target) M(verb) M(argument) M(at_seq)
#define PKM_MEMBERS_Reply(M) M(request_id) M(client) M(node) M(stamp_ns) M(ok) M(message)
#define PKM_MEMBERS_GoalPoint(M) \
  M(offset) M(joints) M(duration_s) M(max_velocity) M(max_acceleration) M(max_jerk) \
  M(max_angular_velocity) M(max_angular_acceleration) M(max_angular_jerk)
#define PKM_MEMBERS_MotionGoal(M) \
  M(robot_id) M(goal_id) M(replace_at_seq) M(client) M(kind) M(space) M(count) M(points)
#define PKM_MEMBERS_GoalStatus(M) \
  M(robot_id) M(goal_id) M(start_seq) M(end_seq) M(stamp_ns) M(fraction) M(state) M(client) \
  M(reason)
// clang-format on

#define PKM_CYCLONE_TYPE(Msg)                                                           \
  template <>                                                                           \
  struct Cyclone<msg::Msg> {                                                            \
    using C = pkm_msg_##Msg;                                                            \
    static const dds_topic_descriptor_t* descriptor() { return &pkm_msg_##Msg##_desc; } \
    static void to(const msg::Msg& m, C& c) { PKM_MEMBERS_##Msg(PKM_TO_C) }             \
    static void from(const C& c, msg::Msg& m) { PKM_MEMBERS_##Msg(PKM_FROM_C) }         \
  };
#define PKM_TO_C(member) copy_member(c.member, m.member());
#define PKM_FROM_C(member) copy_member(m.member(), c.member);
PKM_CYCLONE_TYPE(JointState)
PKM_CYCLONE_TYPE(Setpoint)
PKM_CYCLONE_TYPE(SetpointBatch)
PKM_CYCLONE_TYPE(Effort)
PKM_CYCLONE_TYPE(Command)
PKM_CYCLONE_TYPE(NodeStatus)
PKM_CYCLONE_TYPE(Event)
PKM_CYCLONE_TYPE(Rejection)
PKM_CYCLONE_TYPE(RunResult)
PKM_CYCLONE_TYPE(Resume)
PKM_CYCLONE_TYPE(ActiveController)
PKM_CYCLONE_TYPE(Request)
PKM_CYCLONE_TYPE(Reply)
PKM_CYCLONE_TYPE(GoalPoint)
PKM_CYCLONE_TYPE(MotionGoal)
PKM_CYCLONE_TYPE(GoalStatus)
#undef PKM_CYCLONE_TYPE
#undef PKM_TO_C
#undef PKM_FROM_C

template <class PubSub>
struct Handle final : TypeSupportHandle {
  PubSub* type = new PubSub();
  bool released = false;
  ~Handle() override {
    if (!released) delete type;
  }
  void* vendor_type() override {
    released = true;  // ownership passes to the DDS TypeSupport
    return type;
  }
  const char* type_name() const override { return type->getName(); }
  using Msg = typename PubSub::type;
  void* new_sample() const override { return new Msg(); }
  void delete_sample(void* sample) const noexcept override { delete static_cast<Msg*>(sample); }
  void move_sample(void* dst, void* src) const noexcept override {
    *static_cast<Msg*>(dst) = std::move(*static_cast<Msg*>(src));
  }
  using C = typename Cyclone<Msg>::C;
  static_assert(std::is_trivially_copyable_v<C>, "idlc's C type must be plain (no pointers)");
  const void* cyclone_descriptor() const override { return Cyclone<Msg>::descriptor(); }
  void to_cyclone(const void* msg, void* c_sample) const noexcept override {
    Cyclone<Msg>::to(*static_cast<const Msg*>(msg), *static_cast<C*>(c_sample));
  }
  void from_cyclone(const void* c_sample, void* msg) const noexcept override {
    Cyclone<Msg>::from(*static_cast<const C*>(c_sample), *static_cast<Msg*>(msg));
  }
};

template <class PubSub, class Msg>
bool serialize_with(const Msg& sample, std::vector<std::uint8_t>& out) {
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(
      type.getSerializedSizeProvider(const_cast<Msg*>(&sample))());
  if (!type.serialize(const_cast<Msg*>(&sample), &payload)) return false;
  out.assign(payload.data, payload.data + payload.length);
  return true;
}

template <class PubSub, class Msg>
bool deserialize_with(const std::uint8_t* data, std::size_t size, Msg& out) {
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  std::copy(data, data + size, payload.data);
  payload.length = static_cast<std::uint32_t>(size);
  try {
    return type.deserialize(&payload, &out);
  } catch (...) {  // Fast CDR throws on a short buffer
    return false;
  }
}

}  // namespace

#define PKM_TYPE_SUPPORT(Msg)                                                             \
  template <>                                                                             \
  std::unique_ptr<TypeSupportHandle> make_type_support<msg::Msg>() {                      \
    return std::make_unique<Handle<msg::Msg##PubSubType>>();                              \
  }                                                                                       \
  template <>                                                                             \
  std::string type_name<msg::Msg>() {                                                     \
    return msg::Msg##PubSubType().getName();                                              \
  }                                                                                       \
  template <>                                                                             \
  bool serialize<msg::Msg>(const msg::Msg& sample, std::vector<std::uint8_t>& out) {      \
    return serialize_with<msg::Msg##PubSubType>(sample, out);                             \
  }                                                                                       \
  template <>                                                                             \
  bool deserialize<msg::Msg>(const std::uint8_t* data, std::size_t size, msg::Msg& out) { \
    return deserialize_with<msg::Msg##PubSubType>(data, size, out);                       \
  }
PKM_TYPE_SUPPORT(JointState)
PKM_TYPE_SUPPORT(Setpoint)
PKM_TYPE_SUPPORT(SetpointBatch)
PKM_TYPE_SUPPORT(Effort)
PKM_TYPE_SUPPORT(Command)
PKM_TYPE_SUPPORT(NodeStatus)
PKM_TYPE_SUPPORT(Event)
PKM_TYPE_SUPPORT(Rejection)
PKM_TYPE_SUPPORT(RunResult)
PKM_TYPE_SUPPORT(Resume)
PKM_TYPE_SUPPORT(ActiveController)
PKM_TYPE_SUPPORT(Request)
PKM_TYPE_SUPPORT(Reply)
PKM_TYPE_SUPPORT(MotionGoal)
PKM_TYPE_SUPPORT(GoalStatus)
#undef PKM_TYPE_SUPPORT

}  // namespace pkm::runtime
