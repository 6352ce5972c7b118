#include "pkm/supervisor/plant_states.h"

#include <algorithm>

namespace pkm::supervisor {

PlantStates::PlantStates(const SupervisorConfig& config, int actuators, int dof)
    : robot_id_(config.robot_id),
      samples_(config.samples),
      realtime_(config.realtime),
      dt_(config.dt),
      n_(actuators),
      dof_(dof),
      recent_(static_cast<std::size_t>(std::max(0, config.late_effort_cycles)) + 1) {}

// Beyond the end of the run, beyond the lockstep handshake (the plant sends state k + 1 only once
// command k has arrived), or, in realtime, beyond the plant's clock since the first state.
bool PlantStates::beyond_reach(long long k, std::int64_t now_ns,
                               long long answered) const noexcept {
  if (k < 0 || k > samples_) return true;
  if (k == samples_) return false;  // the end-of-run notice
  if (!realtime_) return k > answered + 1 + kMaxLead;
  if (first_seq_ < 0) return k > kMaxLead;
  const double elapsed = static_cast<double>(now_ns - first_ns_) * 1e-9 / dt_;
  // 1 % for clock-rate differences between hosts.
  return static_cast<double>(k - first_seq_) > 1.01 * std::max(0.0, elapsed) + kMaxLead;
}

PlantStates::Arrival PlantStates::arrive(const msg::JointState& s, std::int64_t now_ns,
                                         long long answered) noexcept {
  if (s.robot_id() != robot_id_) return Arrival::kOtherRobot;  // another cell's plant
  last_heard_ns_ = now_ns;                                     // the plant is alive
  if (have_ && s.seq() == state_.seq()) {
    repeated_ = true;  // lockstep: the plant re-sent it, our command may be lost
    return Arrival::kRepeated;
  }
  if (have_ && s.seq() < state_.seq()) return Arrival::kLate;  // best-effort transport
  if (beyond_reach(static_cast<long long>(s.seq()), now_ns, answered)) return Arrival::kFuture;
  if (first_seq_ < 0) {
    first_seq_ = static_cast<long long>(s.seq());
    first_ns_ = now_ns;
  }
  state_ = s;
  arrived_ns_ = now_ns;
  have_ = true;
  new_ = true;
  RecentState& r = recent_[s.seq() % recent_.size()];
  r.seq = static_cast<long long>(s.seq());
  r.stamp_ns = s.stamp_ns();
  for (int i = 0; i < n_; ++i) r.q[i] = s.q()[i], r.q_dot[i] = s.qdot()[i];
  for (int i = 0; i < dof_; ++i) r.x[i] = s.x()[i];
  return Arrival::kNew;
}

PlantStates::Flags PlantStates::take_flags() noexcept {
  const Flags f{new_, repeated_};
  new_ = repeated_ = false;
  return f;
}

const RecentState* PlantStates::recent(long long k) const noexcept {
  if (k < 0) return nullptr;
  const RecentState& r = recent_[static_cast<std::size_t>(k) % recent_.size()];
  return r.seq == k ? &r : nullptr;
}

const RecentState* PlantStates::answered_by(const msg::Effort* law) const noexcept {
  return law && law->seq() != state_.seq() ? recent(static_cast<long long>(law->seq())) : nullptr;
}

bool PlantStates::drive_fault() const noexcept {
  return have_ && (state_.flags() & msg::STATE_FLAG_DRIVE_FAULT);
}

double PlantStates::silent_s(std::int64_t now_ns) const noexcept {
  return static_cast<double>(now_ns - last_heard_ns_) * 1e-9;
}

void PlantStates::load(JointVector& q, JointVector& q_dot, PoseVector& X) const noexcept {
  for (int i = 0; i < n_; ++i) {
    q[i] = state_.q()[i];
    q_dot[i] = state_.qdot()[i];
  }
  for (int i = 0; i < X.size(); ++i) X[i] = state_.x()[i];
}

}  // namespace pkm::supervisor
