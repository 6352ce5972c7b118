#pragma once
// The drive side's own protection, as a drive set has it: a watchdog on the supervisor's
// commands and a latched fault (CiA 402's Fault state). Pure, allocation-free; a drive bridge
// feeds it what arrived each cycle and applies what it allows (SimulatedDrives does).
//  - A command missing for more than hold_cycles, or the supervisor's liveliness lost, latches a
//    drive fault: no torque, though commands come back, until a command carries a fault reset
//    (that command itself applies no torque: "switch on disabled").
//  - More than one command writer matched latches "foreign writer" for the run: no command can
//    be trusted to be the supervisor's.
#include "pkm/plant_server/drive_bridge.h"

namespace pkm::plant_server {

class DriveGuard {
 public:
  explicit DriveGuard(int hold_cycles) : hold_cycles_(hold_cycles) {}

  /// The CiA 402 states the guard moves through (the ones a running drive set can be in).
  enum class State {
    kOperationEnabled,  ///< the command (or the held one) is applied
    kFault,             ///< latched: no torque until a fault reset
    kSwitchOnDisabled,  ///< the fault reset's own cycle: no torque, enabled from the next
  };

  /// RT. One cycle: whether the command for it arrived (and whether it resets the fault),
  /// whether the supervisor's liveliness is reported lost.
  DriveEvents cycle(bool answered, bool fault_reset, bool liveliness_lost) noexcept;
  /// RT. Every cycle: the command writers matched; true when this latches "foreign writer".
  bool writers(int matched) noexcept;

  /// The command (or the held one) may be applied this cycle.
  bool torque_allowed() const noexcept { return !drive_fault_ && !foreign_writer_ && !reset_now_; }
  State state() const noexcept {
    return drive_fault_ ? State::kFault
           : reset_now_ ? State::kSwitchOnDisabled
                        : State::kOperationEnabled;
  }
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

}  // namespace pkm::plant_server
