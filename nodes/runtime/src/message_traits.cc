#include "pkm/runtime/message_traits.h"

#include <algorithm>

#include <pkm/msg/pkm_msgsPubSubTypes.h>

namespace pkm::runtime {
namespace {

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
PKM_TYPE_SUPPORT(Effort)
PKM_TYPE_SUPPORT(Command)
PKM_TYPE_SUPPORT(NodeStatus)
PKM_TYPE_SUPPORT(Event)
PKM_TYPE_SUPPORT(Request)
PKM_TYPE_SUPPORT(Reply)
#undef PKM_TYPE_SUPPORT

}  // namespace pkm::runtime
