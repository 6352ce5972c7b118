#pragma once
// The one table of QoS profiles, per topic kind. Writers and readers of a topic both take their
// QoS from here, so a DEADLINE offered ≤ requested always matches (dds-notes.md: a mismatch is
// silent in DDS — we surface it as an event instead). Vendor-free.
#include <string_view>

namespace pkm::runtime {

enum class TopicKind {
  kState,      ///< plant → all: best-effort, keep-last 1, deadline ≈ 2 periods
  kSetpoint,   ///< trajectory → controllers: reliable, transient-local, deep (streamed ahead)
  kEffort,     ///< controller → supervisor: reliable, keep-last 1, deadline ≈ 2 periods
  kCommand,    ///< supervisor → plant: reliable, keep-last 1, deadline ≈ 2 periods
  kStatus,     ///< node status: reliable, transient-local, keep-last 1 per node (keyed)
  kEvent,      ///< trips and stops: reliable, transient-local, deep history
  kRejection,  ///< supervisor → logger, every effort not forwarded: reliable, deep keep-last
  kResult,   ///< plant → pkmctl, logger, once at the end: reliable, transient-local, keep-last 1
  kResume,   ///< supervisor → trajectory, controllers, logger: as kResult (the newest in force)
  kActive,   ///< supervisor → controllers, pkmctl, logger: which controller drives; as kResume
  kRequest,  ///< pkmctl → nodes: reliable, keep-all
  kReply,    ///< nodes → pkmctl: reliable, keep-all
  kGoal,     ///< application → trajectory (open-ended cell): reliable, keep-all
  kGoalStatus,  ///< trajectory → applications, logger: reliable, transient-local, deep
};
std::string_view to_string(TopicKind kind) noexcept;

/// How far ahead of the plant the trajectory may stream setpoints (samples), refilled from the
/// plant's status (every 20 ms): 1 s at 1 kHz, 0.1 s at 10 kHz, ≥ 5 status periods at up to
/// 10⁴ lockstep cycles/s. Not deeper: a Fast DDS 2.9 reliable writer's cost grows with its history
/// (depth 2 × window): with 4 096 the trajectory took 60–100 % of a CPU at 1 kHz, fell behind
/// the plant and starved the controller (underruns, a stop); with 1 000, 15 %.
inline constexpr int kSetpointWindow = 1000;

enum class Reliability { kBestEffort, kReliable };
enum class Durability { kVolatile, kTransientLocal };

struct TopicQos {
  Reliability reliability = Reliability::kReliable;
  Durability durability = Durability::kVolatile;
  int history_depth = 1;            ///< keep-last depth; 0 = keep-all
  double deadline_s = 0.0;          ///< 0 = no deadline
  double liveliness_lease_s = 0.0;  ///< automatic liveliness lease; 0 = infinite
};

/// The QoS of `kind` in a loop running with sample period `period_s`.
TopicQos qos_for(TopicKind kind, double period_s);

}  // namespace pkm::runtime
