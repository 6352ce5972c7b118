#pragma once
// The supervisor's part of a graph file turned into the pure libraries' configuration: the
// limits (supervisor/limits), the controlled stops (supervisor/stop) and which stop category
// each tripped check leads to. The graph loader has validated sizes and signs already; the
// libraries validate again (their constructors throw naming the field).
#include <array>
#include <string_view>

#include <pkm/msg/pkm_msgs.h>

#include "pkm/config/graph.pb.h"
#include "pkm/supervisor/controlled_stop.h"
#include "pkm/supervisor/limits.h"

namespace pkm::cell {

/// The check a lost controller (DDS DEADLINE / LIVELINESS on its efforts) is reported as, next to
/// supervisor::Check's.
inline constexpr std::string_view kControllerLost = "controller_lost";

/// Stop category per check, from the graph's reactions over the defaults: non-finite, wrong
/// size, no kinematics → category 0 (nothing sensible to brake with); stale / out-of-order seq →
/// no stop (the sample is rejected and recorded, the last command stays); everything else,
/// including a lost controller → category 1.
class Reactions {
 public:
  explicit Reactions(const pkm::config::SupervisorSpec& spec);
  msg::StopCategory of(supervisor::Check check) const { return by_check_[static_cast<int>(check)]; }
  msg::StopCategory controller_lost() const { return controller_lost_; }

 private:
  std::array<msg::StopCategory, 16> by_check_{};
  msg::StopCategory controller_lost_ = msg::STOP_CAT1;
};

supervisor::Limits make_limits(const pkm::config::SupervisorSpec& spec,
                               const robots::ParallelRobot& robot);
/// `dt`: the control period (a standstill window given in seconds becomes cycles).
supervisor::StopConfig make_stop_config(const pkm::config::ControlledStopSpec& spec, int category,
                                        double dt);
msg::EventReason event_reason(supervisor::Check check);

}  // namespace pkm::cell
