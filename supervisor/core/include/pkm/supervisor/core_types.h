#pragma once
// What the supervisor core and its parts share: its modes, its configuration, the events and
// records it emits, what the process tells it of its DDS endpoints, and where its outputs go.
// Plain data (and one output interface): no behaviour beyond defaults.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <pkm/msg/pkm_msgs.h>

#include "pkm/supervisor/controlled_stop.h"
#include "pkm/supervisor/limits.h"
#include "pkm/supervisor/settings.h"

namespace pkm::supervisor {

enum class Mode : std::uint8_t { kReady, kRunning, kStopping, kHolding, kStopped };
const char* to_string(Mode mode) noexcept;

/// The names a fault is reported as besides the checks' and kControllerLost (limits.h): the
/// drives' own latched fault (their watchdog removed torque) …
inline constexpr std::string_view kDriveFault = "drive_fault";
/// … and the plant gone silent (no state for plant_timeout_s).
inline constexpr std::string_view kPlantLost = "plant_lost";
/// … and two writers for one controller id before the run: the cell does not start.
inline constexpr std::string_view kWriterConflict = "writer_conflict";

/// The event reason a check is reported with.
msg::EventReason event_reason(Check check) noexcept;

/// Stop category per check: the table's defaults (check_info), a lost controller's category 1,
/// and what a graph says over them.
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
  double dt = 0.001;                         ///< control period (s)
  std::int64_t samples = 0;                  ///< states of the run; seq = samples ends it
  std::uint64_t robot_id = 0;                ///< the robot this cell drives
  bool realtime = false;                     ///< realtime (watchdog in cycles) or lockstep
  int deadline_cycles = 5;                   ///< effort_deadline_cycles
  int late_effort_cycles = 0;                ///< realtime: an effort this late is still forwarded
  double hold_drift_max_m = kHoldDriftMaxM;  ///< a category-2 hold drifting further: torque off
  double swap_handover_s = 0.05;             ///< τ of a swap's / a resume's bumpless hand-over
  double resume_lead_s = kResumeLead.default_s;  ///< a reset's cycle to the first re-timed cycle
  double reentry_s = kReentry.default_s;         ///< the re-entry quintic's duration
  double sustained_saturation_s = kSaturationTripAfter.default_s;  ///< saturated this long: a trip
  double plant_timeout_s = kPlantTimeout.default_s;  ///< no state this long: the plant is lost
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
  double standby_wait_s = kStandbyWait.default_s;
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
  bool shutdown = false;    ///< the node is ending (SIGTERM): bring the robot to rest, then end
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

/// A message's seq as the signed count the core compares (−1: none; never wraps in practice).
inline long long as_seq(std::uint64_t seq) noexcept {
  return static_cast<long long>(seq);
}

/// An operator's request answered: accepted or refused, and why.
struct SupervisorReply {
  bool ok = false;
  std::string message;
};

/// The process's clock at the latest input (steady, ns): the core sets it, its parts read it.
struct SupervisorClock {
  std::int64_t now_ns = 0;
};

}  // namespace pkm::supervisor
