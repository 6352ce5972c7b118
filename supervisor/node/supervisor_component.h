#pragma once
// The supervisor component: the process side of SupervisorCore (supervisor_component.cc).
#include "component.h"

namespace pkm::supervisor {

extern const cell::Component kSupervisor;

}  // namespace pkm::supervisor
