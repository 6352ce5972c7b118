#pragma once
// The drive side's own protection, as a drive set has it: a watchdog on the supervisor's
// commands and a latched fault (CiA 402's Fault state). Pure, allocation-free; the plant process
// feeds it what arrived each cycle and applies what it says.
//  - A command missing for more than hold_cycles, or the supervisor's liveliness lost, latches a
//    drive fault: no torque, though commands come back, until a command carries
//    COMMAND_CONTROL_FAULT_RESET (that command itself applies no torque: "switch on disabled").
//  - More than one command writer matched latches "foreign writer" for the run: no command can
//    be trusted to be the supervisor's.
#include <cstdint>

namespace pkm::cell {

class DriveGuard {
 public:
  explicit DriveGuard(int hold_cycles) : hold_cycles_(hold_cycles) {}

  /// What one realtime cycle brought about (the process raises the events and logs).
  struct Cycle {
    bool supervisor_lost = false;  ///< event: the supervisor's liveliness lost, torque off
    bool timed_out = false;        ///< event: no command for hold_cycles + 1 cycles, torque off
    bool commands_back = false;    ///< a command after missed ones, while the fault holds
    bool fault_reset = false;      ///< the fault was reset by this cycle's command (no torque)
  };
  /// RT. A realtime cycle: whether the command for it arrived (and its control bits), whether
  /// the runtime reports the supervisor's liveliness lost.
  Cycle realtime_cycle(bool answered, std::uint16_t control, bool liveliness_lost) noexcept;
  /// RT. Every cycle: the command writers matched; true when this latches "foreign writer".
  bool writers(int matched) noexcept;

  /// The command (or the held one) may be applied this cycle.
  bool torque_allowed() const noexcept { return !drive_fault_ && !foreign_writer_ && !reset_now_; }
  bool drive_fault() const noexcept { return drive_fault_; }
  bool foreign_writer() const noexcept { return foreign_writer_; }
  long long missed_streak() const noexcept { return missed_streak_; }
  int hold_cycles() const noexcept { return hold_cycles_; }

 private:
  int hold_cycles_;
  long long missed_streak_ = 0;
  bool supervisor_lost_ = false, drive_fault_ = false, foreign_writer_ = false;
  bool reset_now_ = false;  // the fault-reset command's own cycle
};

}  // namespace pkm::cell
