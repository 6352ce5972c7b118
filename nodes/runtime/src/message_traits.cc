#include "pkm/runtime/message_traits.h"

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
};
}  // namespace

#define PKM_TYPE_SUPPORT(Msg)                                        \
  template <>                                                        \
  std::unique_ptr<TypeSupportHandle> make_type_support<msg::Msg>() { \
    return std::make_unique<Handle<msg::Msg##PubSubType>>();         \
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
