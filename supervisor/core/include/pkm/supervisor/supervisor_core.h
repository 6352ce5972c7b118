#pragma once
// The supervisor as a pure state machine: the only path from a controller to the drives. Fed the
// plant's states, the controllers' efforts and the operator's requests as plain messages, it
// answers every state with exactly one command — the active controller's effort after the limit
// checks (supervisor/limits), a controlled stop's effort (supervisor/stop, IEC 60204-1
// categories 1 and 2) or torque off (category 0) — and says what happened (events, one record
// per effort not applied, its mode). No DDS, no clock, no I/O: the process around it
// (supervisor/node) moves messages and passes the time in; tests and the fuzz drive it directly.
//
// Modes: ready → running → stopping → holding (category 2) | stopped (categories 0, 1). A trip
// latches a fault that only a reset request clears, refused while its cause persists. Every
// command that leaves, in every mode, has passed the same checks; a stop that cannot be made
// within them is torque off.
//
// Resume: an accepted reset re-times the reference (msg::Resume): the motion paused where the
// stop began and re-enters from the measured pose, from cycle R = the reset's + resume_lead_s
// on (time for the trajectory to stream the re-timed setpoints and the controllers to take
// them). Until R the stop's command stays (the hold, or torque off); from R the controller
// drives again — after a hold bumplessly from the holding effort, after torque off from zero
// through the rate limit — and only efforts computed on the new reference (Effort.segment) are
// forwarded. Controllers restart their law when their reference's segment changes.
//
// Late efforts (realtime): an effort of the active controller that comes after newer states,
// but no more than `late_effort_cycles` after its own and newer than every command sent, is
// still forwarded — as the command for its own state (its seq, the measurement it was computed
// on), after the same checks, at that state's pose (the internal-force bound moves with R [4.47],
// and so does its drive box). The drives run it at its age on their own fresh measurement
// (torque + PD), which beats holding an older command; the plant takes it when its cycle's own
// command did not come. Older ones are stale: rejected, recorded, never applied. Commands leave
// in increasing seq.
//
// Failover: with standbys configured, a lost active controller (below) is replaced by the first
// healthy standby, with an event (REASON_FAILOVER) naming both, through the swap's bumpless
// hand-over; the cell stays on it until an operator swaps back. A standby is healthy when its
// newest effort is ready, finite, on the reference in force and answers a state less than
// `deadline_cycles` old (fresher than the controller it replaces). In realtime a standby that
// answers newer states than the active one takes over after `failover_after_cycles` unanswered
// states already, long before the stop's watchdog (which must sit above the host's stalls).
//
// Standbys in lockstep: the command for a state leaves once the active controller and every
// standby in step have answered it, so that a standby sees every state in order and its law's
// state is the same in every run — a swap (at a named cycle, `request(…, at_seq)`) or a failover
// gives the same efforts run after run. A standby that has not answered within
// `standby_wait_s` (wall time) is out of step (an event): no longer waited for, and no candidate
// for a failover, until it answers the current state again. A lockstep failover takes a standby
// that answered the very state the lost controller did not.
//
// The active controller is announced (msg::ActiveController, `active()`) at each change, so
// that every other controller reports itself a standby.
//
// Watchdog, in the plant's cycles (realtime): the active controller has not answered the last
// `deadline_cycles` states, or none of its efforts was forwarded for as long (it answers, but
// too late, or only with efforts that are rejected) → the configured stop, before the drives'
// own watchdog. Lockstep has no clock: a DDS deadline or liveliness loss confirmed by as long
// a silence in wall time. The plant itself: no state for
// plant_timeout_s (wall time, both modes; a lockstep plant re-sends its state every 20 ms while
// it waits) → the plant is lost: an event, stopped with a fault, and the run is over (the drives'
// own watchdog has removed torque long before; nothing is left to command).
//
// The cell's end: SIGTERM of the supervisor's process (SupervisorLink::shutdown) or a state
// from a plant whose process is ending (STATE_FLAG_SHUTDOWN) is a category 1 stop to rest, then
// torque off (REASON_SHUTDOWN, on record); from then on torque-off commands carry
// COMMAND_CONTROL_ENDING (the plant ends its run on one) and no reset or swap is taken.
//
// The core is a coordinator over parts that each own one concept and are tested alone:
//   PlantStates        the states received (newest, recent ring, the plant's silence)
//   WriterGate         whose efforts these are (identity, bound writer, the start gate)
//   ControllerSet      active, standbys, failover order, scheduled swap
//   EffortArbiter      which effort may become this state's command, and why not
//   ControllerWatchdog the active controller's silence, failover or loss
//   StopMachine        modes, trips, stops (0, 1, 2), the latched fault
//   Resumption         a reset's way back (drives' fault reset, re-timed reference)
//   SaturationWatch    saturated efforts, sustained saturation
//   DriveCommands      the commands that leave, what the drives apply
//   EventRaiser, RejectionRecorder: the events and the records
// The core routes the inputs through them and makes the decisions that span several (a
// rejection that fails over, a take-over, a lost controller, the resume cycle).
//
// RT: on_state(), on_effort() and step() allocate nothing, take no lock and throw nothing
// (fixed-size messages, bounded Eigen types; event texts are formatted into a fixed buffer).
// request() is an operator's action and may allocate.
#include <cstdint>
#include <string_view>

#include <pkm/msg/pkm_msgs.h>

#include "pkm/controllers/hand_over.h"
#include "pkm/robots/parallel_robot.h"
#include "pkm/supervisor/controller_set.h"
#include "pkm/supervisor/controller_watchdog.h"
#include "pkm/supervisor/core_types.h"
#include "pkm/supervisor/drive_commands.h"
#include "pkm/supervisor/effort_arbiter.h"
#include "pkm/supervisor/event_raiser.h"
#include "pkm/supervisor/limits.h"
#include "pkm/supervisor/plant_states.h"
#include "pkm/supervisor/rejection_recorder.h"
#include "pkm/supervisor/rejection_summary.h"
#include "pkm/supervisor/resumption.h"
#include "pkm/supervisor/saturation_watch.h"
#include "pkm/supervisor/stop_machine.h"
#include "pkm/supervisor/writer_gate.h"

namespace pkm::supervisor {

class SupervisorCore {
 public:
  using Reply = SupervisorReply;
  /// How many states an effort may claim beyond the newest one received.
  static constexpr long long kMaxLead = PlantStates::kMaxLead;

  /// Throws std::invalid_argument naming the field when the limits or stops are invalid. `robot`
  /// must outlive the core.
  SupervisorCore(const robots::ParallelRobot& robot, SupervisorConfig config,
                 SupervisorOutputs& out);
  SupervisorCore(const SupervisorCore&) = delete;  // its parts point at one another
  SupervisorCore& operator=(const SupervisorCore&) = delete;

  /// RT. A state from the plant (another robot's are ignored). `now_ns`: the process's clock.
  void on_state(const msg::JointState& state, std::int64_t now_ns) noexcept;
  /// RT. An effort from any controller. `writer`: the DDS writer it came from (runtime
  /// Reader::take(msg, writer)); each controller id answers from one writer only (WriterGate:
  /// another one's efforts under it are refused, on record). 0: not known (no binding checked).
  /// `writer_key`: the writer's participant key (runtime participant_key; 0: not known), checked
  /// against the id's identity where the configuration names one.
  void on_effort(const msg::Effort& effort, std::int64_t now_ns, std::uint64_t writer = 0,
                 std::uint64_t writer_key = 0) noexcept;
  /// RT. A writer is gone (unmatched): the ids bound to it answer from a new one again.
  void on_writer_gone(std::uint64_t writer) noexcept { gate_.on_writer_gone(writer); }
  /// Two writers for one controller id before the run, if any: the cell does not start (torque
  /// off, latched; a reset is refused while both are there).
  const WriterBinding::Conflict& writer_conflict() const noexcept { return gate_.conflict(); }
  /// RT. After the states and efforts that arrived: the watchdog, then this state's command.
  /// False once the plant's end-of-run state has arrived.
  bool step(const SupervisorLink& link) noexcept;
  /// An operator's request (stop [0|1|2], reset, swap ID): accepted or refused, and why.
  /// `at_seq` (swap): from that state on, if it is ahead (0: now).
  Reply request(msg::RequestVerb verb, std::string_view argument, std::string_view client,
                const SupervisorLink& link, std::uint64_t at_seq = 0);
  /// End of run: one closing event per check for the rejections no event told, and the final
  /// mode (running ends as stopped).
  void finish() noexcept;

  Mode mode() const noexcept { return stops_.mode(); }
  /// The newest state's seq (0 before any).
  long long seq() const noexcept { return states_.seq(); }
  bool have_state() const noexcept { return states_.have(); }
  /// The plant is lost, or its end-of-run state has arrived.
  bool done() const noexcept { return states_.done(); }
  const SupervisorCounts& counts() const noexcept { return counts_; }
  /// The parts, for what they tell: the modes and the fault; who drives and what is scheduled;
  /// a reset under way and the reference segment; the watchdog's silences.
  const StopMachine& stops() const noexcept { return stops_; }
  const ControllerSet& controllers() const noexcept { return controllers_; }
  const Resumption& resumption() const noexcept { return resumption_; }
  const ControllerWatchdog& watchdog() const noexcept { return watchdog_; }

 private:
  /// A judged effort that is not forwarded: recorded; an event for the first of its check and
  /// then at most one per 100 ms, or the stop its reaction says (a non-finite effort of the
  /// active controller: a failover first, if a standby is healthy).
  void reject_effort(const msg::Effort& effort, const Verdict& verdict) noexcept;
  /// Controller `c` drives from the current state on (a swap; a failover: the active one lost,
  /// `why`), through the bumpless hand-over from what the drives apply.
  void make_active(int c, msg::EventReason reason, const char* why = nullptr) noexcept;
  /// The active controller is lost (`why`): the first healthy standby, or the configured stop.
  void controller_lost(const char* why) noexcept;
  /// The swap scheduled for this cycle, if due (checked as a swap request is).
  void scheduled_swap() noexcept;
  /// The resume cycle: the stop ends, the controller drives again.
  void complete_reset() noexcept;
  /// This state's command, by mode.
  void command_cycle() noexcept;
  /// Running: the pending effort, checked, as this state's command. False when it tripped into
  /// a stop (the stop then commands this cycle).
  bool forward() noexcept;
  /// Why a reset must be refused now (empty: it may go ahead).
  std::string reset_refusal(const SupervisorLink& link);

  const robots::ParallelRobot* robot_;
  SupervisorConfig config_;
  SupervisorOutputs* out_;
  int n_;
  SupervisorClock clock_;
  SupervisorCounts counts_;
  LimitChecker checker_;
  PlantStates states_;
  EventRaiser events_;
  RejectionRecorder records_;
  Resumption resumption_;
  ControllerWatchdog watchdog_;
  ControllerSet controllers_;
  DriveCommands commands_;
  StopMachine stops_;
  EffortArbiter arbiter_;
  WriterGate gate_;
  SaturationWatch saturation_;
  RejectionSummary summary_;
  controllers::HandOver handover_;
  long long handed_at_ = -1;  // seq of the last effort forwarded through it
  JointVector q_, q_dot_, tau_, out_tau_;
  PoseVector X_, answered_X_;  // the newest state's pose; a late effort's state's, for its checks
};

}  // namespace pkm::supervisor
