#pragma once
// Maps each generated message type to its generated type support (fastddsgen's PubSubType),
// behind an opaque handle so that endpoint.h stays free of vendor headers.
#include <memory>

namespace pkm::msg {
class JointState;
class Setpoint;
class Effort;
class Command;
class NodeStatus;
class Event;
class Request;
class Reply;
}  // namespace pkm::msg

namespace pkm::runtime {

/// Owns one vendor type-support object (defined in runtime/src/message_traits.cc).
struct TypeSupportHandle {
  virtual ~TypeSupportHandle() = default;
  virtual void* vendor_type() = 0;  ///< eprosima::fastdds::dds::TopicDataType*, released to DDS
  virtual const char* type_name() const = 0;
};

template <class Msg>
std::unique_ptr<TypeSupportHandle> make_type_support();

template <>
std::unique_ptr<TypeSupportHandle> make_type_support<msg::JointState>();
template <>
std::unique_ptr<TypeSupportHandle> make_type_support<msg::Setpoint>();
template <>
std::unique_ptr<TypeSupportHandle> make_type_support<msg::Effort>();
template <>
std::unique_ptr<TypeSupportHandle> make_type_support<msg::Command>();
template <>
std::unique_ptr<TypeSupportHandle> make_type_support<msg::NodeStatus>();
template <>
std::unique_ptr<TypeSupportHandle> make_type_support<msg::Event>();
template <>
std::unique_ptr<TypeSupportHandle> make_type_support<msg::Request>();
template <>
std::unique_ptr<TypeSupportHandle> make_type_support<msg::Reply>();

}  // namespace pkm::runtime
