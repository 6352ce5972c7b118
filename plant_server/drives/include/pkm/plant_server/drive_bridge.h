#pragma once
// The drive-bridge seam: what plant_server needs from a drive set, real (CiA 402 drives with
// encoders and holding brakes behind a fieldbus) or simulated (SimulatedDrives). Pure: no DDS,
// no I/O; the process moves the supervisor's commands in and the encoders and status word out.
//
// One cycle, in this order:
//   read_encoders(t)               the joints (and the platform's pose) at the cycle's start;
//   command(c) or no_command(...)  what arrived from the supervisor for this cycle (or the last
//                                  one is held: its torque + PD law runs on, on the drives'
//                                  measurement); the drives' own watchdog and latched fault
//                                  decide what may be applied
//                                  (DriveEvents says what changed: the process raises and logs);
//   command_writers(n)             more than one writer of commands latches torque off for the
//                                  run (a second writer cannot be told from the supervisor);
//   write_efforts()                the efforts go to the motors, or, torque off, the brakes hold
//                                  the axes; status_word() then says which.
// Torque off is always the drives' decision too: a command that disables them, a latched drive
// fault (watchdog, lost supervisor) or a foreign writer engages the brakes.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "pkm/sim/drive_command.h"
#include "pkm/types.h"

namespace pkm::plant_server {

/// The status word's bits. Their values are the state message's STATE_FLAG_* (the process
/// copies the word into the state it publishes; it checks the values at compile time).
enum DriveStatusBit : std::uint32_t {
  kStatusSimulated = 1,    ///< the drive set is the simulator
  kStatusTorqueOn = 2,     ///< enabled: efforts applied
  kStatusBrakesOn = 4,     ///< holding brakes engaged (torque off)
  kStatusCommandHeld = 8,  ///< no command this cycle: the last one is held
  kStatusDriveFault = 16,  ///< latched fault (watchdog, lost supervisor): needs a fault reset
  kStatusSaturated = 32,   ///< the effort applied was clipped (by the drives or the supervisor)
};

/// The encoders at a cycle's start. The platform's pose is what a drive bridge would get from
/// the forward geometry of q; the simulator knows it exactly.
struct Encoders {
  JointVector q, q_dot;
  PoseVector X;
};

enum class ReadStatus {
  kOk,
  kOutOfWorkspace,  ///< the platform is outside its workspace (no valid geometry)
  kFailed,          ///< the drive set could not be sampled (simulated: the last period's
                    ///< integration failed)
};

/// The supervisor's command for one cycle (CiA 402: controlword and targets).
struct DriveCommand {
  bool enable = false;       ///< torque on; false: efforts zero and brakes engaged
  bool fault_reset = false;  ///< leave a latched drive fault (this cycle itself applies none)
  bool saturated = false;    ///< the supervisor clipped the effort (reported in the status word)
  /// Cycles since the state it answers: 0 fresh; > 0 a late command (realtime: the newest answer
  /// that came, for an earlier state), whose law the drives evaluate at that age.
  int age = 0;
  /// Target efforts (N·m or N) with the law's PD part, evaluated by the drives every cycle on
  /// their own measurement (kp = kd = 0: pure torque). sim/drive_command.h.
  sim::TorquePdCommand law;

  /// A pure torque command.
  static DriveCommand torque(bool enable, bool fault_reset, const JointVector& effort) {
    return {enable, fault_reset, false, 0, sim::TorquePdCommand::torque(effort)};
  }
};

/// What one cycle's command, or its absence, changed in the drives (the process raises the
/// events and logs; a real bridge sees the same in its status word's transitions).
struct DriveEvents {
  bool supervisor_lost = false;  ///< the supervisor's liveliness lost: torque off at once
  bool timed_out = false;        ///< no command for hold_cycles + 1 cycles: torque off (once)
  bool commands_back = false;    ///< a command after missed ones while the fault holds
  bool fault_reset = false;      ///< this cycle's command reset the latched fault (no torque)
  /// Commands missed in a row: so far, or, when a command ends the streak, the streak it ended.
  long long missed_streak = 0;
  bool foreign_writer = false;  ///< a second command writer latched torque off for the run
  int command_writers = 0;      ///< … how many were matched
};

/// What the process reports of a cycle's DriveEvents: a torque-off event (a category 0 stop)
/// or a log line. The texts are the ones operators and tests look for.
struct DriveNotice {
  enum class Kind { kSupervisorLost, kCommandsBack, kFaultReset, kCommandTimeout, kForeignWriter };
  Kind kind;
  bool torque_off = false;  ///< an event that removed torque; else a log line
  bool warning = false;     ///< a log line's level: warning, else info
  std::string text;
  double value = std::nan(""), limit = std::nan("");  ///< the event's value and its limit
};
/// The notices of `e`, in the order the drives met them (empty, allocation-free, when nothing
/// happened). `hold_cycles`: the watchdog's limit, for its event.
std::vector<DriveNotice> notices(const DriveEvents& e, int hold_cycles);

/// What reached the motors in one cycle.
struct AppliedEffort {
  JointVector commanded;  ///< the command's law on this cycle's measurement (fresh: its efforts;
                          ///< held: extrapolated); zero when torque is off
  JointVector applied;    ///< after the drives (saturation, their delay)
  bool clipped = false;   ///< an effort was saturated
};

class DriveBridge {
 public:
  virtual ~DriveBridge() = default;

  virtual int actuator_count() const noexcept = 0;
  virtual int pose_dof() const noexcept = 0;

  /// RT. The encoders at time t, the start of a cycle (one period after the last write).
  [[nodiscard]] virtual ReadStatus read_encoders(double t, Encoders& out) noexcept = 0;
  /// RT. The command for this cycle arrived.
  virtual DriveEvents command(const DriveCommand& command) noexcept = 0;
  /// RT. No command for this cycle: the last one is held while the watchdog allows.
  /// `supervisor_lost`: the supervisor's commands lost their liveliness.
  virtual DriveEvents no_command(bool supervisor_lost) noexcept = 0;
  /// RT. The writers of commands matched now; true when this latches "foreign writer".
  virtual bool command_writers(int matched) noexcept = 0;
  /// RT. This cycle's efforts to the motors (or the brakes on). Valid until the next call.
  virtual const AppliedEffort& write_efforts() noexcept = 0;
  /// DriveStatusBit flags after the last write_efforts().
  virtual std::uint32_t status_word() const noexcept = 0;
};

}  // namespace pkm::plant_server
