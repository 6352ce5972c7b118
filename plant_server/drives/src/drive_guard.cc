#include "pkm/plant_server/drive_guard.h"

namespace pkm::plant_server {

DriveEvents DriveGuard::cycle(bool answered, bool fault_reset, bool liveliness_lost) noexcept {
  DriveEvents c;
  reset_now_ = false;
  if (liveliness_lost && !supervisor_lost_ && !answered) {
    // The supervisor's process is gone (its command writer lost liveliness): whatever it last
    // said, the drives remove torque now.
    supervisor_lost_ = true;
    c.supervisor_lost = true;
  }
  if (answered) {
    c.commands_back = drive_fault_ && missed_streak_ > 0;
    c.missed_streak = missed_streak_;  // the streak this command ends
    missed_streak_ = 0;
    supervisor_lost_ = false;
    if (drive_fault_ && fault_reset) {
      drive_fault_ = false;
      reset_now_ = true;
      c.fault_reset = true;
    }
  } else {
    ++missed_streak_;  // the last command is held for a bounded number of cycles
    c.missed_streak = missed_streak_;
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

}  // namespace pkm::plant_server

namespace pkm::plant_server {

std::vector<DriveNotice> notices(const DriveEvents& e, int hold_cycles) {
  using K = DriveNotice::Kind;
  std::vector<DriveNotice> v;
  if (e.supervisor_lost)
    v.push_back({K::kSupervisorLost, true, false,
                 "supervisor lost (liveliness of its commands): torque off"});
  if (e.commands_back)
    v.push_back({K::kCommandsBack, false, true,
                 "commands are back after " + std::to_string(e.missed_streak) +
                     " missed cycles: torque stays off until a fault reset"});
  if (e.fault_reset)
    v.push_back({K::kFaultReset, false, false,
                 "fault reset by the supervisor: torque with its next command"});
  if (e.timed_out)
    v.push_back({K::kCommandTimeout, true, false,
                 "no command for " + std::to_string(e.missed_streak) +
                     " cycles: torque off (drive-side watchdog)",
                 static_cast<double>(e.missed_streak), static_cast<double>(hold_cycles)});
  if (e.foreign_writer)
    v.push_back({K::kForeignWriter, true, false,
                 std::to_string(e.command_writers) +
                     " command writers matched (only the supervisor may command): torque off",
                 static_cast<double>(e.command_writers), 1.0});
  return v;
}

}  // namespace pkm::plant_server
