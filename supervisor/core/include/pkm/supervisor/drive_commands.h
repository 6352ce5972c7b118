#pragma once
// The commands that leave for the drives: one per state, in increasing seq, for the state it
// answers (the newest, or a late effort's own), carrying — torque + PD — the law's feedback and
// reference rates within a box in which the worst case was checked (LimitChecker::effort_box),
// else a pure torque. It keeps what the drives apply (the rate limit's baseline) and, held over
// missed cycles, what they make of the last command at the current state's age.
// RT: send(), resend() and drives_effort() allocate nothing and throw nothing.
#include <cstdint>

#include <pkm/msg/pkm_msgs.h>

#include "pkm/sim/drive_command.h"
#include "pkm/supervisor/core_types.h"
#include "pkm/supervisor/limits.h"
#include "pkm/types.h"

namespace pkm::supervisor {

class PlantStates;
class Resumption;

/// The fields a torque + PD command takes from an effort are usable: finite, gains ≥ 0 (a
/// negative or non-finite gain would make the drives' feedback push away from the reference),
/// a horizon in [0, 1] s. False with the verdict (kNonFinite) when not.
bool drive_fields_ok(const msg::Effort& effort, int actuators, Verdict& verdict) noexcept;

class DriveCommands {
 public:
  DriveCommands(const SupervisorConfig& config, int actuators, LimitChecker& checker,
                SupervisorOutputs& out, const PlantStates& states, const Resumption& resumption,
                const SupervisorClock& clock);

  /// RT. The command `tau` in `mode`. `law`: the effort tau comes from (its PD gains and
  /// reference go to the drives in torque + PD mode; a late one's command answers its own
  /// state); null: a pure torque command. `saturated`: the checks brought tau within a limit.
  /// True when it answered an older state than the newest (a late effort).
  bool send(msg::CommandMode mode, const JointVector& tau, const msg::Effort* law = nullptr,
            bool saturated = false) noexcept;
  /// RT. The cell is ending: torque-off commands say so from now on (COMMAND_CONTROL_ENDING).
  void set_ending() noexcept { ending_ = true; }
  /// RT. The last command again (lockstep recovery: the plant re-sent its state).
  void resend() noexcept { out_->command(command_); }
  /// The newest seq a command answered (−1: none yet).
  long long answered() const noexcept { return answered_; }
  const msg::Command& last() const noexcept { return command_; }
  /// What the drives apply: the last command's tau (zero after torque off).
  const JointVector& applied() const noexcept { return applied_; }
  /// RT. What the drives apply at the current state absent a new command: the last command, or,
  /// held over missed cycles, that command as the drives evaluate it at this state's age.
  const JointVector& drives_effort() noexcept;

 private:
  const PlantStates* states_;
  const Resumption* resumption_;
  const SupervisorClock* clock_;
  LimitChecker* checker_;
  SupervisorOutputs* out_;
  int n_;
  bool torque_pd_;
  double dt_;
  msg::Command command_;
  long long answered_ = -1;
  bool ending_ = false;
  JointVector applied_, box_min_, box_max_;
  sim::TorquePdCommand held_;  // the last command as the drives hold it (drives_effort)
  JointVector held_q_, held_q_dot_, held_effort_;
};

}  // namespace pkm::supervisor
