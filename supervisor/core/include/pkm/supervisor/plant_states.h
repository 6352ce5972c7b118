#pragma once
// The plant's states as the supervisor has received them: the newest, whether it is new or a
// re-send since the last step, the few before it that a late effort may answer (ring), and when
// the plant last spoke. A state that claims a seq the plant cannot have reached (beyond the run,
// the lockstep handshake or, in realtime, the plant's clock since its first state) is refused:
// it would make every genuine state after it look old. RT: arrive() allocates nothing.
#include <array>
#include <cstdint>
#include <vector>

#include <pkm/msg/pkm_msgs.h>

#include "pkm/supervisor/core_types.h"
#include "pkm/types.h"

namespace pkm::supervisor {

/// A state a late effort may answer: what its command says it was computed on, and its pose
/// (a late effort is judged there).
struct RecentState {
  long long seq = -1;
  std::int64_t stamp_ns = 0;
  std::array<double, kMaxActuators> q{}, q_dot{};
  std::array<double, kMaxDof> x{};
};

class PlantStates {
 public:
  /// How many states an effort may claim beyond the newest one received (the supervisor may
  /// receive an answer before its copy of the state), and a state beyond the plant's clock.
  static constexpr long long kMaxLead = 3;

  enum class Arrival { kOtherRobot, kRepeated, kLate, kFuture, kNew };

  PlantStates(const SupervisorConfig& config, int actuators, int dof);

  /// RT. A state at `now_ns`; `answered`: the newest seq commanded (the lockstep handshake).
  Arrival arrive(const msg::JointState& state, std::int64_t now_ns, long long answered) noexcept;
  /// RT. Whether a new state, and a re-sent one, arrived since the last call.
  struct Flags {
    bool new_state = false, repeated = false;
  };
  Flags take_flags() noexcept;

  bool have() const noexcept { return have_; }
  const msg::JointState& newest() const noexcept { return state_; }
  /// The newest state's seq (0 before any).
  long long seq() const noexcept { return have_ ? static_cast<long long>(state_.seq()) : 0; }
  /// One of the last late_effort_cycles + 1 states, by seq, or null.
  const RecentState* recent(long long seq) const noexcept;
  /// The older state a command on `law` answers (a late effort: its own), or null: the newest.
  const RecentState* answered_by(const msg::Effort* law) const noexcept;
  bool drive_fault() const noexcept;
  /// When the newest state arrived; when the first did; how long the plant has been silent.
  std::int64_t arrived_ns() const noexcept { return arrived_ns_; }
  std::int64_t first_ns() const noexcept { return first_ns_; }
  double silent_s(std::int64_t now_ns) const noexcept;
  /// The plant was declared lost: the run is over.
  void mark_lost() noexcept { lost_ = true; }
  /// The plant is lost, or its end-of-run state (seq = samples) has arrived.
  bool done() const noexcept { return lost_ || (have_ && seq() >= samples_); }
  /// The newest state's q, q̇ and X into the (sized) vectors.
  void load(JointVector& q, JointVector& q_dot, PoseVector& X) const noexcept;

 private:
  bool beyond_reach(long long k, std::int64_t now_ns, long long answered) const noexcept;

  std::uint64_t robot_id_;
  long long samples_;
  bool realtime_;
  double dt_;
  int n_, dof_;
  msg::JointState state_;
  bool have_ = false, new_ = false, repeated_ = false, lost_ = false;
  long long first_seq_ = -1;
  std::int64_t first_ns_ = 0, arrived_ns_ = 0, last_heard_ns_ = 0;
  std::vector<RecentState> recent_;  // by seq modulo late_effort_cycles + 1
};

}  // namespace pkm::supervisor
