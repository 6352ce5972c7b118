#pragma once
namespace pkm::recording {
/// The text of idl/pkm_msgs.idl (the omgidl schema of every recorded channel).
const char* message_idl();
}  // namespace pkm::recording
