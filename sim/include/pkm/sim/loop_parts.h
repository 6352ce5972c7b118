#pragma once
// The two halves of a control loop and its scoring, written once: ClosedLoop runs them in one
// process; the distributed cell runs PlantSide in plant_server and ControllerSide in the
// controller node, so both give the same numbers.
#include <algorithm>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "pkm/controllers/controller.h"
#include "pkm/references/joint_reference.h"
#include "pkm/robots/plant_dynamics.h"
#include "pkm/sim/drive_command.h"
#include "pkm/trajectory/trajectory.h"

namespace pkm::sim {

/// What real drives and sensors do that the ideal plant does not. All off by default.
/// Commands lost or delayed on the way to the drives (seeded): random drops, periodic bursts,
/// and whole-cycle delays.
struct CommandLossSpec {
  double drop_probability = 0.0;   ///< per cycle, in [0, 1)
  int burst_cycles = 0;            ///< consecutive cycles lost per burst
  double burst_every_s = 0.0;      ///< period of the bursts (the first at this time); 0 = none
  int delay_cycles = 0;            ///< a delayed command arrives this many cycles late …
  double delay_probability = 0.0;  ///< … each one with this probability (1: every command)
  std::uint64_t seed = 1;
};

/// What becomes of cycle k's command on its way to the drives.
enum class CommandFate : std::uint8_t { kOnTime, kLost, kDelayed };

struct SensorActuatorRealism {
  double encoder_counts_per_unit = 0.0;  ///< counts per rad (rotary) or per m (linear); 0 = ideal
  double position_noise_std = 0.0;       ///< added to the quantised position (rad or m)
  /// Velocity from the backward difference of the measured position, low-passed with this
  /// cut-off (Hz); 0 = the true joint rate is measured.
  double velocity_filter_hz = 0.0;
  bool saturate = true;           ///< clip efforts at the actuator limits
  bool one_sample_delay = false;  ///< the effort computed at k is applied during k+1
  std::uint64_t seed = 1;
  CommandLossSpec command_loss;  ///< the link's losses (in-process and lockstep runs)
  /// The drives take torque + PD commands (sim/drive_command.h): over a lost command they keep
  /// the law's feedback running on their own measurement. False: pure torque, the last one held.
  bool torque_pd = true;
  /// … and with the reference this far ahead, to interpolate over a miss (0: extrapolate).
  double reference_horizon_s = 0.08;
};

/// The loss model: what becomes of cycle k's command. Deterministic for a seed, allocation-free.
class CommandLoss {
 public:
  CommandLoss() = default;  ///< loses nothing
  CommandLoss(const CommandLossSpec& spec, double dt);
  /// RT. Call once per cycle, in cycle order (the random draws are one sequence; the delay's
  /// draws are a second one, so adding a delay leaves the drops where they were).
  CommandFate fate(long long k) noexcept;
  int delay_cycles() const noexcept { return spec_.delay_cycles; }
  long long lost_count() const noexcept { return lost_; }
  long long delayed_count() const noexcept { return delayed_; }

 private:
  CommandLossSpec spec_;
  long long burst_period_ = 0;  // cycles
  std::mt19937_64 rng_, delay_rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  long long lost_ = 0, delayed_ = 0;
};

/// The commands the loss model delayed, on their way: put when sent, taken on the cycle they
/// arrive — by the drives only if they answer a newer state than the command last applied (then
/// run at their age). Fixed-size (delay + 1 slots, allocated once); used by the in-process loop
/// and by plant_server alike.
template <typename Command>
class CommandDelayLine {
 public:
  explicit CommandDelayLine(int delay_cycles)
      : delay_(delay_cycles), slots_(static_cast<std::size_t>(delay_cycles) + 1) {}
  /// RT. The command for state `seq`, sent at cycle k: it arrives at k + delay.
  void put(long long k, long long seq, const Command& command) noexcept {
    Slot& s = slots_[static_cast<std::size_t>(k + delay_) % slots_.size()];
    s = {k + delay_, seq, command};
  }
  /// RT. The command arriving at cycle k, if it answers a state after `applied_seq`.
  bool take(long long k, long long applied_seq, Command& command, long long& seq) noexcept {
    Slot& s = slots_[static_cast<std::size_t>(k) % slots_.size()];
    const bool usable = s.arrives == k && s.seq > applied_seq;
    if (usable) command = s.command, seq = s.seq;
    if (s.arrives == k) s.arrives = -1;
    return usable;
  }

 private:
  struct Slot {
    long long arrives = -1, seq = -1;
    Command command{};
  };
  int delay_;
  std::vector<Slot> slots_;
};

/// Which command reaches the drives at a cycle: the cycle's own, or a late one (realtime, none in
/// time), through the link's loss model — lost, or delayed whole cycles (a delayed command
/// arrives later and runs at its age unless a newer one came). Never a command older than the
/// last applied, nor than the drives would hold one (`hold_cycles`). The in-process loop and
/// plant_server both take their commands through it, so a lossy lockstep cell equals the
/// in-process run. Fixed-size after construction.
template <typename Command>
class CommandLink {
 public:
  CommandLink(const CommandLossSpec& loss, double dt,
              long long hold_cycles = std::numeric_limits<int>::max())
      : loss_(loss, dt), delayed_(loss_.delay_cycles()), hold_cycles_(hold_cycles) {}

  /// The oldest state a late command may answer at cycle k and still be applied.
  long long oldest(long long k) const noexcept { return k - hold_cycles_; }
  /// The state the command last applied answers (-1: none yet).
  long long applied_seq() const noexcept { return applied_seq_; }

  struct Taken {
    bool answered = false;  ///< the cycle's own command reached the drives
    bool late = false;      ///< … or an older one did, run at `age`
    long long age = 0;      ///< cycles since the state the late command answers
    bool applied() const noexcept { return answered || late; }
  };
  /// RT. Cycle k (once each, in order): `cmd`, for state `seq`, answers state k (`answered`), or
  /// is a late command (`late`), or neither. Returns what reaches the drives; `cmd` then holds
  /// it when applied().
  Taken take(long long k, long long seq, bool answered, bool late, Command& cmd) noexcept {
    Taken t{answered, late, 0};
    // Cycle 0 never: there is no command to hold.
    if (const CommandFate fate = k > 0 ? loss_.fate(k) : CommandFate::kOnTime;
        fate != CommandFate::kOnTime) {
      if (fate == CommandFate::kDelayed && t.applied()) delayed_.put(k, seq, cmd);
      t.answered = t.late = false;
    }
    if (!t.applied() && delayed_.take(k, std::max(applied_seq_, oldest(k) - 1), cmd, seq))
      t.late = true;
    if (t.late) t.age = k - seq;
    if (t.applied()) applied_seq_ = seq;
    return t;
  }

 private:
  CommandLoss loss_;
  CommandDelayLine<Command> delayed_;
  long long hold_cycles_;
  long long applied_seq_ = -1;
};

struct PayloadEvent {
  double time_s = 0.0;
  double mass_kg = 0.0;
  double inertia_kgm2 = 0.0;
};

/// The plant side: true dynamics, sensors and drives (what plant_server hosts). Deterministic.
class PlantSide {
 public:
  PlantSide(robots::PlantDynamics plant, SensorActuatorRealism realism,
            std::vector<PayloadEvent> payload_events, const PoseVector& start_pose, double dt);

  /// RT. Sample at time t: applies the payload events that are due, evaluates the plant and
  /// fills the measured joints. Not kOk: the plant left its workspace.
  robots::GeometryStatus measure(double t, JointVector& q, JointVector& q_dot) noexcept;
  /// RT. The drives: `command` is saturated (if configured; `clipped` says whether it was) and
  /// delayed one sample (if configured); `applied` is what the motors get this sample.
  void actuate(const JointVector& command, JointVector& applied, bool& clipped) noexcept;
  /// RT. Integrates the plant over dt with `applied` held (zero-order hold).
  robots::GeometryStatus integrate(const JointVector& applied) noexcept;
  /// RT. The holding brakes instead of integration: the platform is held where it is, at rest
  /// (an ideal brake; what the drives do on torque off: safe torque off engages the brakes).
  void hold_brakes() noexcept { state_.X_dot.setZero(); }
  const SensorActuatorRealism& realism() const noexcept { return realism_; }
  double dt() const noexcept { return dt_; }
  /// The actuators' effort limits (what actuate() saturates at, when it does).
  const JointVector& effort_limits() const noexcept { return limits_; }

  const robots::PlantState& state() const { return state_; }
  /// The true kinematics at the last measure() (q = IK(X), Jm …).
  const robots::Kinematics& truth() const { return at_state_.k; }
  const robots::PlantDynamics& plant() const { return plant_; }

 private:
  robots::PlantDynamics plant_;
  SensorActuatorRealism realism_;
  std::vector<PayloadEvent> events_;
  std::size_t next_event_ = 0;
  double dt_;
  robots::PlantState state_;
  robots::PlantEvaluation at_state_;  // measured, then reused as RK4's first stage
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
  bool first_ = true;
  double filter_alpha_ = 1.0;
  JointVector q_previous_, q_dot_filtered_, pending_, limits_;
};

/// What the drives did with the previous cycle's command, as the state reports it
/// (JointState.flags and .applied).
struct DriveFeedback {
  bool held = false;       ///< the previous command was lost: an older one was applied
  bool saturated = false;  ///< an effort was clipped at its limit
  const JointVector* applied = nullptr;  ///< the efforts the motors got (null: not reported)
  bool applied_as_computed() const noexcept { return !held && !saturated; }
};

/// The controller side: FK of the measured joints (warm-started the same way every time), the
/// desired kinematics from the setpoint, and the law (what the controller node hosts).
class ControllerSide {
 public:
  ControllerSide(std::unique_ptr<controllers::Controller> law, double dt);

  /// RT. The effort for one sample. Not kOk: FK of the measured joints failed (effort zero).
  /// `drives`: what became of the previous command. Not applied as computed, the law freezes
  /// its integrators and adaptation for this sample; held (lost), the law also hands over from
  /// the effort the drives applied, so that its first effort to arrive after a burst of lost
  /// commands continues what the drives were doing (then the offset decays, handover_time_s).
  robots::GeometryStatus step(double t, const JointVector& q, const JointVector& q_dot,
                              const trajectory::CartesianSample& setpoint,
                              const DriveFeedback& drives, JointVector& effort) noexcept;

  /// RT. The law restarts from its initial state (estimates at their initial values,
  /// integrators at zero, the forward kinematics guessed from the reference again): while the
  /// drives are torque-off (brakes on), and when a reset re-times the reference, so that the
  /// first effort of the re-entry comes from a law started on the measured state, not from one
  /// that integrated the error through the whole stop.
  void restart() noexcept {
    law_->reset();
    first_ = true;
  }

  controllers::Controller& law() { return *law_; }
  const references::JointReference& reference() const { return reference_; }
  /// The kinematics of the measured joints at the last step() (FK, Jm, Jm⁺).
  const robots::Kinematics& measured() const { return measured_; }
  /// RT. The reference `horizon_s` ahead of the last step()'s (its setpoint `ahead`), for the
  /// drives to interpolate over a miss. Not called (or not kOk): the command has no horizon.
  robots::GeometryStatus look_ahead(const trajectory::CartesianSample& ahead,
                                    double horizon_s) noexcept;
  /// RT. The torque + PD command of the last step(): its effort, the measurement and reference
  /// it answers, the law's PD gains (zero with `torque_only`), an unbounded box (in process
  /// there is no supervisor: the drives' saturation clips).
  void drive_command(const JointVector& q, const JointVector& q_dot, const JointVector& effort,
                     bool torque_only, TorquePdCommand& command) const noexcept;

 private:
  std::unique_ptr<controllers::Controller> law_;
  double dt_;
  bool first_ = true;
  PoseVector X_guess_, X_dot_previous_;
  references::JointReference reference_, ahead_;
  robots::Kinematics desired_, measured_, ahead_kinematics_;
  double horizon_s_ = 0.0;  // of ahead_, 0 without one
};

struct Sample {
  double time_s;
  PoseVector X_desired, X_true;
  JointVector q_desired, q_true, effort;
};

struct RunResult {
  int samples = 0;
  double rmse_translation_mm = 0;  ///< [5.7] over the robot's translation axes
  double rmse_rotation_deg = 0;    ///< [5.8] over α (0 when the robot has none)
  double rmse_joint = 0;           ///< [5.9] deg for rotary, mm for linear joints
  JointVector max_abs_effort;      ///< per actuator (N·m or N)
  double saturated_fraction = 0;   ///< share of samples with at least one effort clipped
  double rms_internal_force = 0;   ///< RMS of ‖(I − R)Γ‖ (redundant robots)
  std::vector<controllers::Diagnostic> final_diagnostics;
  bool plant_fault = false;  ///< the plant left its workspace/singular: run stopped
  std::string fault;
};

/// The thesis's criteria [5.7–5.9] against the plant's truth, accumulated sample by sample.
class TrackingMetrics {
 public:
  explicit TrackingMetrics(const robots::ParallelRobot& plant_robot);
  /// RT. One sample: the setpoint, the plant state and truth at it, the applied effort.
  /// `reference` may pass the desired joints already computed for this setpoint on a robot of
  /// the same geometry (robots::same_geometry), saving the plant-side IK.
  void add(const trajectory::CartesianSample& setpoint, const robots::PlantState& state,
           const robots::Kinematics& truth, const JointVector& applied, bool clipped,
           const references::JointReference* reference = nullptr,
           Sample* sample = nullptr) noexcept;
  RunResult result() const;

 private:
  const robots::ParallelRobot& robot_;
  references::JointReference reference_;
  robots::Kinematics desired_;
  double sum_t_ = 0, sum_r_ = 0, sum_j_ = 0, sum_internal_ = 0;
  int samples_ = 0, saturated_ = 0;
  JointVector max_abs_effort_;
};

}  // namespace pkm::sim
