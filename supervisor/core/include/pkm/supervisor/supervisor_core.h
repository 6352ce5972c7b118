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
// RT: on_state(), on_effort() and step() allocate nothing, take no lock and throw nothing
// (fixed-size messages, bounded Eigen types; event texts are formatted into a fixed buffer).
// request() is an operator's action and may allocate.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <pkm/msg/pkm_msgs.h>

#include "pkm/controllers/hand_over.h"
#include "pkm/robots/parallel_robot.h"
#include "pkm/sim/drive_command.h"
#include "pkm/supervisor/controlled_stop.h"
#include "pkm/supervisor/limits.h"
#include "pkm/supervisor/rejection_summary.h"
#include "pkm/supervisor/silence_histogram.h"
#include "pkm/supervisor/writer_binding.h"

namespace pkm::supervisor {

enum class Mode : std::uint8_t { kReady, kRunning, kStopping, kHolding, kStopped };
const char* to_string(Mode mode) noexcept;

/// The name a lost controller (watchdog) is reported and configured as, next to Check's.
inline constexpr std::string_view kControllerLost = "controller_lost";
/// … and the drives' own latched fault (their watchdog removed torque).
inline constexpr std::string_view kDriveFault = "drive_fault";
/// … and the plant gone silent (no state for plant_timeout_s).
inline constexpr std::string_view kPlantLost = "plant_lost";
/// … and two writers for one controller id before the run: the cell does not start.
inline constexpr std::string_view kWriterConflict = "writer_conflict";

/// The event reason a check is reported with.
msg::EventReason event_reason(Check check) noexcept;

/// Stop category per check. Defaults: non-finite, wrong size or robot, no kinematics → category
/// 0 (nothing sensible to brake with); stale, out-of-order and future seqs → no stop (the sample
/// is rejected and recorded, the last command stays); everything else, a lost controller
/// included → category 1.
struct Reactions {
  Reactions();
  std::array<msg::StopCategory, kCheckCount> by_check{};
  msg::StopCategory controller_lost = msg::STOP_CAT1;
  msg::StopCategory of(Check c) const noexcept { return by_check[static_cast<int>(c)]; }
};

struct SupervisorConfig {
  Limits limits;
  StopConfig stop1, stop2;  ///< categories 1 and 2
  Reactions reactions;
  double dt = 0.001;                    ///< control period (s)
  std::int64_t samples = 0;             ///< states of the run; seq = samples ends it
  std::uint64_t robot_id = 0;           ///< the robot this cell drives
  bool realtime = false;                ///< realtime (watchdog in cycles) or lockstep
  int deadline_cycles = 5;              ///< effort_deadline_cycles
  int late_effort_cycles = 0;           ///< realtime: an effort this late is still forwarded
  double hold_drift_max_m = 0.002;      ///< a category-2 hold drifting further: torque off
  double swap_handover_s = 0.05;        ///< τ of a swap's / a resume's bumpless hand-over
  double resume_lead_s = 0.2;           ///< a reset's cycle to the first re-timed cycle
  double reentry_s = 1.0;               ///< the re-entry quintic's duration
  double sustained_saturation_s = 0.2;  ///< saturated this long without a break: a trip
  double plant_timeout_s = 2.0;         ///< no state this long (wall time): the plant is lost
  /// The drives take torque + PD commands: a controller's command carries its law's PD gains and
  /// reference rates, in a box within which the worst case was checked. False: pure torque.
  bool torque_pd = true;
  /// … and the reference this far ahead (s; the scenario's reference_horizon_s): a controlled
  /// stop's commands carry its profile's reference at t + H, exact (the profile is known).
  double reference_horizon_s = 0.08;
  std::vector<std::string> controllers;  ///< every controller id of the graph
  /// DDS Security: per controller id, the participant key of the one identity that may write
  /// its efforts (runtime::identity_participant_key of its node's certificate); empty, or 0 for
  /// an id: any identity (a plain cell: the writer binding alone).
  std::vector<std::uint64_t> controller_keys;
  std::string active;  ///< the one active at start
  /// Hot standbys, in order: when the active controller is lost (silent for the watchdog's
  /// cycles, only too late or not-ready answers, liveliness lost, or a non-finite effort), the
  /// first one that answers the current states with finite, ready efforts on the reference in
  /// force takes over — bumplessly, as a swap does — instead of the stop. None healthy: the stop.
  std::vector<std::string> failover;
  /// Realtime: a standby answering newer states takes over once the active has not answered
  /// this many (in [1, deadline_cycles]); the stop's watchdog stays at deadline_cycles. A graph's
  /// default is 20 ms of cycles (scenarios::Graph::failover_after_cycles, measured there).
  int failover_after_cycles = 3;
  /// Lockstep: how long (wall time, s) a command waits for a standby's answer to its state
  /// before that standby is out of step.
  double standby_wait_s = 1.0;
};

/// An event for the process to publish (fixed-size: formatted without allocating).
struct SupervisorEvent {
  msg::EventReason reason = msg::REASON_NONE;
  msg::StopCategory stop = msg::STOP_NONE;
  std::uint64_t seq = 0;
  int actuator = -1;
  double value = 0, limit = 0;
  std::array<char, 240> text{};
};

/// What the process knows of its DDS endpoints at a step.
struct SupervisorLink {
  std::int64_t now_ns = 0;  ///< the process's clock (steady, ns)
  int effort_writers = 1;   ///< writers matched on the effort topic
  int deadline_missed = 0;  ///< DEADLINE misses on the efforts since the last step
  int liveliness_lost = 0;  ///< effort writers whose liveliness was lost since the last step
};

/// Where the core's outputs go: DDS writers in the process, vectors in the tests.
class SupervisorOutputs {
 public:
  virtual ~SupervisorOutputs() = default;
  virtual void command(const msg::Command& command) = 0;
  virtual void rejection(const msg::Rejection& rejection) = 0;
  virtual void event(const SupervisorEvent& event) = 0;
  /// The mode or the fault changed (`why`: a short cause).
  virtual void mode_changed(std::string_view why) = 0;
  /// A line for the log (information, not an event).
  virtual void note(std::string_view text) = 0;
  /// An accepted reset's re-timed reference, for the trajectory and the controllers.
  virtual void resume(const msg::Resume& resume) = 0;
  /// The active controller changed (swap, failover); the process announces it to the cell.
  virtual void active(const msg::ActiveController& active) = 0;
};

/// What the supervisor did with the efforts, in all.
struct SupervisorCounts {
  long long rejected = 0, saturated = 0, shadows = 0, repeats = 0, not_ready = 0;
  long long unforwarded = 0, superseded = 0, state_not_seen = 0, future_states = 0;
  long long old_reference = 0;   ///< the active's efforts on a reference a resume replaced
  long long late_forwarded = 0;  ///< forwarded for an older state than the newest (realtime)
  long long failovers = 0;       ///< automatic take-overs by a standby
  long long foreign = 0;         ///< efforts under an id from another writer than its own
  std::array<long long, 5> while_stopped{};  ///< per Mode: efforts not applied in that mode
};

class SupervisorCore {
 public:
  /// How many states an effort may claim beyond the newest one received (the supervisor may
  /// receive an answer before its copy of the state), and a state beyond the plant's clock.
  static constexpr long long kMaxLead = 3;

  /// Throws std::invalid_argument naming the field when the limits or stops are invalid. `robot`
  /// must outlive the core.
  SupervisorCore(const robots::ParallelRobot& robot, SupervisorConfig config,
                 SupervisorOutputs& out);

  /// RT. A state from the plant (another robot's are ignored). `now_ns`: the process's clock.
  void on_state(const msg::JointState& state, std::int64_t now_ns) noexcept;
  /// RT. An effort from any controller. `writer`: the DDS writer it came from (runtime
  /// Reader::take(msg, writer)); each controller id answers from one writer only (WriterBinding:
  /// another one's efforts under it are refused, on record). 0: not known (no binding checked).
  /// `writer_key`: the writer's participant key (runtime participant_key; 0: not known), checked
  /// against the id's identity where the configuration names one.
  void on_effort(const msg::Effort& effort, std::int64_t now_ns, std::uint64_t writer = 0,
                 std::uint64_t writer_key = 0) noexcept;
  /// RT. A writer is gone (unmatched): the ids bound to it answer from a new one again.
  void on_writer_gone(std::uint64_t writer) noexcept { binding_.on_writer_gone(writer); }
  /// Two writers for one controller id before the run, if any: the cell does not start (torque
  /// off, latched; a reset is refused while both are there).
  const WriterBinding::Conflict& writer_conflict() const noexcept { return binding_.conflict(); }
  /// RT. After the states and efforts that arrived: the watchdog, then this state's command.
  /// False once the plant's end-of-run state has arrived.
  bool step(const SupervisorLink& link) noexcept;
  /// An operator's request (stop [0|1|2], reset, swap ID): accepted or refused, and why.
  struct Reply {
    bool ok = false;
    std::string message;
  };
  /// `at_seq` (swap): from that state on, if it is ahead (0: now).
  Reply request(msg::RequestVerb verb, std::string_view argument, std::string_view client,
                const SupervisorLink& link, std::uint64_t at_seq = 0);
  /// End of run: one closing event per check for the rejections no event told, and the final
  /// mode (running ends as stopped).
  void finish() noexcept;

  Mode mode() const noexcept { return mode_; }
  bool fault() const noexcept { return fault_; }
  std::string_view fault_cause() const noexcept { return fault_cause_; }
  /// The NodeStatus state the mode maps to (stopped with a fault: NODE_FAULT).
  msg::NodeState node_state() const noexcept;
  const std::string& active() const noexcept { return controllers_[active_].id; }
  /// Who drives since when, and why (the start: the configured one, REASON_NONE).
  const msg::ActiveController& active_record() const noexcept { return active_record_; }
  /// A swap scheduled for a cycle ahead: its controller and cycle (−1: none).
  long long scheduled_swap_at() const noexcept { return swap_at_; }
  bool done() const noexcept { return plant_lost_ || (have_state_ && seq() >= config_.samples); }
  /// The reference segment in force (0: the run's own; n after the n-th resume).
  std::uint32_t segment() const noexcept { return segment_; }
  /// A reset accepted, waiting for its resume cycle.
  bool resuming() const noexcept { return resuming_; }
  /// The newest state's seq (0 before any).
  long long seq() const noexcept { return have_state_ ? static_cast<long long>(state_.seq()) : 0; }
  bool have_state() const noexcept { return have_state_; }
  const SupervisorCounts& counts() const noexcept { return counts_; }
  /// Realtime: the active controller's silences while a standby answered (the first second of
  /// the clocked run apart), what the failover default is chosen from.
  const SilenceHistogram& silences() const noexcept { return silences_; }
  const SupervisorConfig& config() const noexcept { return config_; }

 private:
  struct ControllerSlot {
    std::string id;
    msg::Effort newest;  // its newest effort (shadows answer every state too): for a swap
  };
  void raise(msg::EventReason reason, msg::StopCategory stop, int actuator, double value,
             double limit, const char* format, ...) noexcept __attribute__((format(printf, 7, 8)));
  /// `law`: the controller's effort tau comes from (its PD gains and reference go to the drives
  /// in torque + PD mode); null: a pure torque command (torque off, or a stop whose reference ahead
  /// is unreachable). `saturated`: the checks brought tau within a limit.
  void send(msg::CommandMode mode, const JointVector& tau, const msg::Effort* law = nullptr,
            bool saturated = false) noexcept;
  void drive_box(const JointVector& tau) noexcept;
  /// The active controller's effort for state `claimed`, older than the newest, may still be
  /// forwarded (realtime, running, within late_effort_cycles, newer than every command sent).
  bool late_but_usable(long long claimed) const noexcept;
  long long late_allowance() const noexcept {
    return config_.realtime ? config_.late_effort_cycles : 0;
  }
  bool drive_fields_ok(const msg::Effort& e, Verdict& v) const noexcept;
  void load_state() noexcept;
  void set_mode(Mode mode, std::string_view why) noexcept;
  void enter_stop(msg::StopCategory stop, std::string_view why) noexcept;
  void torque_off(std::string_view why) noexcept;  // mode stopped, the stop abandoned
  void cancel_reset() noexcept;
  void trip(const Verdict& v, msg::StopCategory stop) noexcept;
  void reject_effort(const msg::Effort& e, const Verdict& v) noexcept;
  void record(const msg::Effort& e, std::string_view check, msg::EventReason reason, int actuator,
              double value, double limit, long long count) noexcept;
  void not_forwarded(const msg::Effort& e, std::string_view why, long long& count) noexcept;
  void controller_lost(const char* why_format, long long a, long long b) noexcept;
  /// False (refused, on record) for an effort from another identity or writer than its id's.
  bool from_its_own_writer(const msg::Effort& e, int c, std::uint64_t writer,
                           std::uint64_t writer_key) noexcept;
  void refuse_foreign(const msg::Effort& e, const char* check, const char* what, std::uint64_t got,
                      std::uint64_t own) noexcept;
  void file_active_effort(const msg::Effort& effort, long long claimed, long long newest,
                          bool future, bool on_reference, bool resent) noexcept;
  bool start_waits_for_writers(const SupervisorLink& link) const noexcept;
  /// The gate's conflict: the cell does not start (once; the efforts stay on record).
  void refuse_start(const msg::Effort& e, int c) noexcept;
  /// on_effort(): keeps controller c's newest effort; true for a re-sent answer.
  bool keep_newest(int c, const msg::Effort& effort) noexcept;
  /// step(), realtime: failover or the controller-lost stop, in the plant's cycles.
  void realtime_watchdog(const SupervisorLink& link) noexcept;
  /// Some controller other than the active one answers a state newer than the active's newest.
  bool standby_fresher() const noexcept;
  /// The first healthy standby of config.failover (its index), or −1; with `fresher_than` ≥ 0,
  /// only one whose newest effort answers a newer state than that.
  int healthy_standby(long long fresher_than = -1) const noexcept;
  /// Controller `c` becomes the active one from the current state on (swap, failover).
  void make_active(int c, msg::EventReason reason) noexcept;
  /// What the drives apply at the current state absent a new command: the last command sent,
  /// or, held over missed cycles, that command as the drives evaluate it at this state's age.
  const JointVector& drives_effort() noexcept;
  /// Why controller `c` cannot take over now (a swap), or null.
  const char* swap_refusal(int c) const noexcept;
  /// Lockstep: every standby in step has answered the current state (or fell out of step).
  bool standbys_answered() noexcept;
  /// The swap scheduled for this cycle, if due.
  void scheduled_swap() noexcept;
  /// The active controller, lost (`why`), is replaced by standby `c`.
  void fail_over(int c, const char* why) noexcept;
  void begin_resume() noexcept;
  void complete_reset() noexcept;
  void command_cycle() noexcept;
  /// command_cycle(): the pending effort's checks, at the pose of the state it answers.
  const CheckResult& check_pending() noexcept;
  void run_stop() noexcept;
  bool drive_fault() const noexcept;
  std::string reset_refusal(const SupervisorLink& link);
  int controller_index(std::string_view id) const noexcept;
  bool future_state(const msg::JointState& s, std::int64_t now_ns) const noexcept;

  const robots::ParallelRobot* robot_;
  SupervisorConfig config_;
  SupervisorOutputs* out_;
  int n_;
  LimitChecker checker_;
  ControlledStop stop1_, stop2_;
  controllers::HandOver handover_;
  long long handed_at_ = -1;  // seq of the last effort forwarded through it
  std::vector<ControllerSlot> controllers_;
  std::vector<int> failover_;  // config.failover as controller indices, in order
  int active_ = 0;
  msg::ActiveController active_record_;
  std::vector<char> in_step_;  // lockstep: per controller, waited for (answers every state)
  std::int64_t state_ns_ = 0;  // when the current state arrived
  int swap_to_ = -1;           // a swap scheduled for cycle swap_at_
  long long swap_at_ = -1;
  std::string swap_by_;
  long long saturation_trip_cycles_;

  Mode mode_ = Mode::kReady;
  bool fault_ = false;
  std::string_view fault_cause_;  // a static name (a check's, kControllerLost, kDriveFault)
  std::string reset_by_;          // who asked for the reset under way
  bool resetting_ = false;        // waiting for the drives' fault reset
  bool resuming_ = false;         // waiting for the resume cycle
  long long paused_at_ = -1;      // the first cycle the controller no longer drove
  long long resume_at_ = 0;       // from this cycle on, efforts of segment_ only
  std::uint32_t segment_ = 0;
  long long resume_lead_cycles_, reentry_cycles_;
  msg::Resume resume_;
  ControlledStop* stopping_ = nullptr;
  msg::JointState state_;
  bool have_state_ = false, new_state_ = false, repeated_state_ = false;
  long long answered_ = -1;  // seq of the last state a command was sent for
  std::int64_t now_ns_ = 0;  // the clock at the latest input
  std::int64_t first_state_ns_ = 0;
  std::int64_t last_state_ns_ = 0;  // when the plant last sent a state (a re-sent one too)
  bool plant_lost_ = false;
  long long first_state_seq_ = -1;
  std::int64_t last_active_effort_ns_ = 0;
  long long last_active_effort_seq_ = -1;  // the newest seq the active controller answered
  bool seen_active_effort_ = false;
  bool dds_flagged_ = false;  // DEADLINE missed or LIVELINESS lost since its last effort
  long long saturated_streak_ = 0;
  SupervisorCounts counts_;
  RejectionSummary summary_, saturation_summary_;
  SilenceHistogram silences_;
  WriterBinding binding_;
  long long foreign_event_at_ = -1;  // the seq of the last foreign-writer event
  bool start_refused_ = false;       // the gate's conflict was raised
  // The states a late effort may answer, by seq modulo their count (late_effort_cycles + 1):
  // what its command says it was computed on.
  // Its pose too: a late effort is judged at it (command_cycle).
  struct RecentState {
    long long seq = -1;
    std::int64_t stamp_ns = 0;
    std::array<double, kMaxActuators> q{}, q_dot{};
    std::array<double, kMaxDof> x{};
  };
  std::vector<RecentState> recent_;
  const RecentState* recent(long long seq) const noexcept;
  /// The older state a command on `law` answers (a late effort: its own), or null: the newest.
  const RecentState* answered_state(const msg::Effort* law) const noexcept;
  long long last_forward_at_ = -1;      // the newest state's seq when its effort was last forwarded
  std::optional<msg::Effort> pending_;  // the active controller's effort to command next (for
                                        // the current state, or realtime a late one)
  std::optional<msg::Effort> early_;    // … or for a state not yet received
  std::array<long long, kCheckCount> trips_{};  // per check, tripping verdicts
  msg::Command command_;
  StopDriveLaw stop_law_;    // a stop's PD part and reference, for the drives
  msg::Effort stop_effort_;  // … in the fields send() takes them from
  msg::Rejection rejection_;
  SupervisorEvent event_;
  JointVector q_, q_dot_, tau_, out_tau_, scratch_, applied_, box_min_, box_max_;
  sim::TorquePdCommand held_;  // the last command as the drives hold it (drives_effort)
  JointVector held_q_, held_q_dot_, held_effort_;
  PoseVector X_;
  PoseVector answered_X_;  // a late effort's state's pose, for its checks
  robots::Kinematics k_measured_;
};

}  // namespace pkm::supervisor
