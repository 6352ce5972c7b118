#pragma once
// The supervisor's modes and its stops (IEC 60204-1): ready → running → stopping → holding
// (category 2) | stopped (categories 0, 1). A trip latches a fault that only a reset clears; a
// hold is watched as closely as the motion (any trip in it is torque off); a stop that cannot be
// made within the limits is torque off. While not running it makes the command of each cycle:
// torque off, or the controlled stop's effort after the same checks as a controller's.
// RT: everything but the constructor and the reset's refusals allocates nothing, throws nothing.
#include <array>
#include <string>
#include <string_view>

#include "pkm/robots/parallel_robot.h"
#include "pkm/supervisor/controlled_stop.h"
#include "pkm/supervisor/core_types.h"
#include "pkm/supervisor/limits.h"

namespace pkm::supervisor {

class ControllerWatchdog;
class DriveCommands;
class EventRaiser;
class PlantStates;
class Resumption;

class StopMachine {
 public:
  /// The parts it works with (they outlive it).
  struct Parts {
    const PlantStates& states;
    DriveCommands& commands;
    LimitChecker& checker;
    EventRaiser& events;
    Resumption& resumption;
    ControllerWatchdog& watchdog;
    SupervisorOutputs& out;
  };
  /// Throws std::invalid_argument naming the field when a stop's configuration is invalid.
  StopMachine(const robots::ParallelRobot& robot, const SupervisorConfig& config, Parts parts);

  Mode mode() const noexcept { return mode_; }
  bool fault() const noexcept { return fault_; }
  /// A static name: a check's, kControllerLost, kDriveFault, kPlantLost, kWriterConflict.
  std::string_view fault_cause() const noexcept { return fault_cause_; }
  /// The NodeStatus state the mode maps to (stopped with a fault: NODE_FAULT).
  msg::NodeState node_state() const noexcept;
  /// The first cycle the controller no longer drove (−1: it has not stopped).
  long long paused_at() const noexcept { return paused_at_; }

  /// RT. The mode changes (or is announced again: a swap), `why` for the outputs.
  void set_mode(Mode mode, std::string_view why) noexcept;
  /// RT. A stop of category `stop` (0: torque off at once); a reset under way is called off.
  void stop(msg::StopCategory stop, std::string_view why) noexcept;
  /// RT. Mode stopped, torque off, the stop abandoned.
  void torque_off(std::string_view why) noexcept;
  /// RT. A tripping verdict and its reaction: an event, the fault latched, the stop.
  void trip(const Verdict& verdict, msg::StopCategory stop) noexcept;
  /// RT. The fault latched with `cause` (a static name), replacing an earlier one.
  void latch(std::string_view cause) noexcept;
  /// RT. The resume cycle: the stop ended, its trips forgotten, the fault cleared.
  void clear_for_resume() noexcept;
  /// RT. The cell is ending (`why`): a category 1 stop to rest, then torque off, on record
  /// (REASON_SHUTDOWN); a reset under way is called off, a hold or a category 2 stop becomes
  /// category 1, torque-off commands say the cell is ending. Nothing more when nothing moves.
  /// Once only.
  void shutdown(std::string_view why) noexcept;
  /// shutdown() was called: the cell is ending (no reset, no swap).
  bool ending() const noexcept { return ending_; }
  /// Nothing moves: torque off (stopped), or never started (ready).
  bool at_rest() const noexcept { return mode_ == Mode::kStopped || mode_ == Mode::kReady; }
  /// RT. The end of the run: running or ready ends as stopped.
  void end_of_run() noexcept;
  /// RT. This state's command while not running: torque off, or the stop's next effort.
  void command() noexcept;

  /// Why a reset is refused for what is under way (empty: none), and for a cause that persists
  /// at the newest state (not at standstill after torque off, a state limit broken).
  std::string refusal_under_way() const;
  std::string refusal_cause_persists();

 private:
  void run_stop() noexcept;
  /// The stop's PD part and reference for the drives (torque + PD), or null: a pure torque.
  const msg::Effort* stop_drive_law() noexcept;

  const robots::ParallelRobot* robot_;
  const SupervisorConfig* config_;
  Parts parts_;
  int n_;
  Mode mode_ = Mode::kReady;
  bool fault_ = false;
  bool ending_ = false;
  std::string_view fault_cause_;
  std::array<long long, kCheckCount> trips_{};  // per check, tripping verdicts
  ControlledStop stop1_, stop2_;
  ControlledStop* stopping_ = nullptr;
  long long paused_at_ = -1;
  LimitChecker probe_;       // a reset's check of the state, afresh (made once: no allocation)
  StopDriveLaw stop_law_;    // a stop's PD part and reference, for the drives
  msg::Effort stop_effort_;  // … in the fields DriveCommands::send takes them from
  JointVector q_, q_dot_, tau_, out_tau_;
  PoseVector X_;
  robots::Kinematics k_measured_;
};

}  // namespace pkm::supervisor
