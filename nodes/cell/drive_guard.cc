#include "drive_guard.h"

#include <pkm/msg/pkm_msgs.h>

namespace pkm::cell {

DriveGuard::Cycle DriveGuard::realtime_cycle(bool answered, std::uint16_t control,
                                             bool liveliness_lost) noexcept {
  Cycle c;
  reset_now_ = false;
  if (liveliness_lost && !supervisor_lost_ && !answered) {
    // The supervisor's process is gone (its command writer lost liveliness): whatever it last
    // said, the drives remove torque now.
    supervisor_lost_ = true;
    c.supervisor_lost = true;
  }
  if (answered) {
    c.commands_back = drive_fault_ && missed_streak_ > 0;
    missed_streak_ = 0;
    supervisor_lost_ = false;
    if (drive_fault_ && (control & msg::COMMAND_CONTROL_FAULT_RESET)) {
      drive_fault_ = false;
      reset_now_ = true;
      c.fault_reset = true;
    }
  } else {
    ++missed_streak_;  // the last command is held for a bounded number of cycles
    c.timed_out = missed_streak_ == hold_cycles_ + 1;
  }
  if (missed_streak_ > hold_cycles_ || supervisor_lost_) drive_fault_ = true;
  return c;
}

bool DriveGuard::writers(int matched) noexcept {
  if (matched <= 1 || foreign_writer_) return false;
  foreign_writer_ = true;
  return true;
}

}  // namespace pkm::cell
