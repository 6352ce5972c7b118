#pragma once
// Maps each generated message type to its generated type supports (fastddsgen's PubSubType, and
// idlc's C type for Cyclone), behind an opaque handle so that endpoint.h stays free of vendor
// headers.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace pkm::msg {
class JointState;
class Setpoint;
class SetpointBatch;
class Effort;
class Command;
class NodeStatus;
class Event;
class Rejection;
class RunResult;
class Resume;
class ActiveController;
class Request;
class Reply;
class MotionGoal;
class GoalStatus;
}  // namespace pkm::msg

namespace pkm::runtime {

/// Owns one vendor type-support object (defined in runtime/src/message_traits.cc).
struct TypeSupportHandle {
  virtual ~TypeSupportHandle() = default;
  virtual void* vendor_type() = 0;  ///< eprosima::fastdds::dds::TopicDataType*, released to DDS
  virtual const char* type_name() const = 0;
  // Cyclone DDS: idlc's C type of the same IDL struct, and field-by-field copies between it and
  // the pkm::msg class (no allocation: the C types have fixed arrays and char[N+1] strings).
  virtual const void* cyclone_descriptor() const = 0;  ///< const dds_topic_descriptor_t*
  virtual void to_cyclone(const void* msg, void* c_sample) const noexcept = 0;
  virtual void from_cyclone(const void* c_sample, void* msg) const noexcept = 0;
  // Type-erased sample storage, for the runtime's own receive buffer (endpoint.cc).
  virtual void* new_sample() const = 0;
  virtual void delete_sample(void* sample) const noexcept = 0;
  /// *dst = std::move(*src), both of this type (allocation-free for the bounded types).
  virtual void move_sample(void* dst, void* src) const noexcept = 0;
};

template <class Msg>
std::unique_ptr<TypeSupportHandle> make_type_support();

template <>
std::unique_ptr<TypeSupportHandle> make_type_support<msg::JointState>();
template <>
std::unique_ptr<TypeSupportHandle> make_type_support<msg::Setpoint>();
template <>
std::unique_ptr<TypeSupportHandle> make_type_support<msg::SetpointBatch>();
template <>
std::unique_ptr<TypeSupportHandle> make_type_support<msg::Effort>();
template <>
std::unique_ptr<TypeSupportHandle> make_type_support<msg::Command>();
template <>
std::unique_ptr<TypeSupportHandle> make_type_support<msg::NodeStatus>();
template <>
std::unique_ptr<TypeSupportHandle> make_type_support<msg::Event>();
template <>
std::unique_ptr<TypeSupportHandle> make_type_support<msg::Rejection>();
template <>
std::unique_ptr<TypeSupportHandle> make_type_support<msg::RunResult>();
template <>
std::unique_ptr<TypeSupportHandle> make_type_support<msg::Resume>();
template <>
std::unique_ptr<TypeSupportHandle> make_type_support<msg::ActiveController>();
template <>
std::unique_ptr<TypeSupportHandle> make_type_support<msg::Request>();
template <>
std::unique_ptr<TypeSupportHandle> make_type_support<msg::Reply>();
template <>
std::unique_ptr<TypeSupportHandle> make_type_support<msg::MotionGoal>();
template <>
std::unique_ptr<TypeSupportHandle> make_type_support<msg::GoalStatus>();

/// The registered type name, e.g. "pkm::msg::JointState".
template <class Msg>
std::string type_name();
/// The CDR bytes of `sample` exactly as DDS puts them on the wire (encapsulation included).
template <class Msg>
bool serialize(const Msg& sample, std::vector<std::uint8_t>& out);
/// The inverse: false when the bytes do not decode as Msg.
template <class Msg>
bool deserialize(const std::uint8_t* data, std::size_t size, Msg& out);

// Defined in message_traits.cc for every message type.
#define PKM_DECLARE_MESSAGE(Msg)                                         \
  template <>                                                            \
  std::string type_name<msg::Msg>();                                     \
  template <>                                                            \
  bool serialize<msg::Msg>(const msg::Msg&, std::vector<std::uint8_t>&); \
  template <>                                                            \
  bool deserialize<msg::Msg>(const std::uint8_t*, std::size_t, msg::Msg&);
PKM_DECLARE_MESSAGE(JointState)
PKM_DECLARE_MESSAGE(Setpoint)
PKM_DECLARE_MESSAGE(SetpointBatch)
PKM_DECLARE_MESSAGE(Effort)
PKM_DECLARE_MESSAGE(Command)
PKM_DECLARE_MESSAGE(NodeStatus)
PKM_DECLARE_MESSAGE(Event)
PKM_DECLARE_MESSAGE(Rejection)
PKM_DECLARE_MESSAGE(RunResult)
PKM_DECLARE_MESSAGE(Resume)
PKM_DECLARE_MESSAGE(ActiveController)
PKM_DECLARE_MESSAGE(Request)
PKM_DECLARE_MESSAGE(Reply)
PKM_DECLARE_MESSAGE(MotionGoal)
PKM_DECLARE_MESSAGE(GoalStatus)
#undef PKM_DECLARE_MESSAGE

}  // namespace pkm::runtime
