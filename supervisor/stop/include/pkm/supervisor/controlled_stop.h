#pragma once
// The supervisor's controlled stops, IEC 60204-1 §9.2.2 stop categories 1 and 2: the platform is
// braked along a bounded-jerk profile by a tracking law with power on; at standstill category 1
// hands back to the caller to remove power (brakes, STO), category 2 keeps holding the reached
// pose with the law until reset. Pure: no I/O, no DDS; start() and step() are real-time safe
// (no allocation, no lock, no exception — bounded Eigen types only).
#include <array>
#include <memory>
#include <string>

#include "pkm/controllers/controller.h"
#include "pkm/controllers/parameters.h"
#include "pkm/references/joint_reference.h"
#include "pkm/robots/parallel_robot.h"
#include "pkm/supervisor/settings.h"
#include "pkm/trajectory/trajectory.h"
#include "pkm/types.h"

namespace pkm::supervisor {

/// The bounds a stop profile respects, per axis type: each of x, y, z has the translational pair,
/// α the angular pair. All must be positive and finite.
struct StopLimits {
  double max_deceleration = 10.0;          ///< m/s², per translation axis
  double max_jerk = 500.0;                 ///< m/s³, per translation axis
  double max_angular_deceleration = 50.0;  ///< rad/s², α
  double max_angular_jerk = 2500.0;        ///< rad/s³, α
  bool valid() const noexcept;
};

/// A time-optimal bounded-jerk stop from a moving state, PER AXIS: each of x, y, z, α brings its
/// own velocity and acceleration to zero as fast as |ẍ| ≤ D and |x⃛| ≤ J allow (a jerk ramp, an
/// optional constant-deceleration plateau, a jerk ramp to zero: the time-optimal profile of a
/// velocity target in online trajectory generation, here in closed form).
///
/// Why per axis and not along the velocity direction: (1) the limits are per axis (they come
/// from what each axis's actuators can do), so the per-axis profile is the shortest stop they
/// allow, and the stopping time/distance a risk assessment needs (ISO 13855) are the smallest
/// and exactly known; (2) it starts from the measured acceleration on every axis, including the
/// lateral acceleration of a curved path, which a profile along the velocity cannot represent
/// without a second, lateral profile; (3) the cost — the path is not straight, an axis that
/// stops sooner leaves the others to finish — stays inside the box spanned by the per-axis
/// excursions, which is what stopping_distance_m() bounds. With the same limits on x, y, z the
/// acceleration norm may reach √3·D: configure D/√3 where a magnitude bound is wanted (payload).
///
/// Coordinates: trajectory::CartesianSample convention, (x, y, z, α) offsets from home; axes a
/// robot lacks are simply zero. A value type: planning and sampling allocate nothing.
class StopProfile {
 public:
  /// At rest at offset zero (duration 0).
  StopProfile() = default;
  /// RT. The stop from `position`, `velocity`, `acceleration` (offsets from home; m, m/s, m/s²;
  /// rad, rad/s, rad/s² for α) under `limits`. Invalid limits or non-finite inputs give a profile
  /// at rest at `position` (at zero if that is not finite either) with valid() false.
  StopProfile(const Xyza& position, const Xyza& velocity, const Xyza& acceleration,
              const StopLimits& limits) noexcept;

  bool valid() const noexcept { return valid_; }
  /// RT. The reference `time_since_stop_s` after the stop began, echoed in time_s. Clamped to
  /// [0, stopping_time_s()]: before 0 (or NaN) the initial (moving) state, after the end the
  /// final pose at rest (zero velocity and acceleration, exactly).
  trajectory::CartesianSample sample(double time_since_stop_s) const noexcept;

  /// When the last axis reaches rest [s].
  double stopping_time_s() const noexcept { return duration_s_; }
  /// When `axis` (0..3 = x, y, z, α) reaches rest [s].
  double axis_stopping_time_s(int axis) const noexcept;
  /// Where the profile comes to rest (offset from home).
  const Xyza& final_position() const noexcept { return final_position_; }
  const Xyza& initial_position() const noexcept { return origin_; }
  /// Per axis, max over the stop of |x(t) − x(0)| (m, rad): the final displacement, or more when
  /// an opposing initial acceleration makes the axis reverse.
  const Xyza& excursion() const noexcept { return excursion_; }
  /// Upper bound of max_t |P(t) − P(0)| over the translation: ‖(excursion x, y, z)‖ (exact when
  /// no axis reverses, as then every |x_i(t) − x_i(0)| grows monotonically) [m].
  double stopping_distance_m() const noexcept { return excursion_.head<3>().norm(); }
  /// max_t |α(t) − α(0)| [rad].
  double stopping_angle_rad() const noexcept { return excursion_[3]; }

 private:
  /// State of one axis at a segment boundary.
  struct Knot {
    double x = 0, v = 0, a = 0;
  };
  /// One axis: three constant-jerk segments (some may be of zero length).
  struct AxisStop {
    std::array<double, 3> duration{0, 0, 0};  ///< s
    std::array<double, 3> jerk{0, 0, 0};      ///< m/s³ or rad/s³
    std::array<Knot, 4> knots;                ///< state at the start of each segment, and at rest
    double total_s = 0;
  };
  static AxisStop plan_axis(double x0, double v0, double a0, double max_acceleration,
                            double max_jerk) noexcept;
  static double axis_excursion(const AxisStop& axis) noexcept;
  static Knot evaluate(const AxisStop& axis, double t) noexcept;

  bool valid_ = true;
  std::array<AxisStop, 4> axes_{};
  Xyza origin_ = Xyza::Zero();
  Xyza final_position_ = Xyza::Zero();
  Xyza excursion_ = Xyza::Zero();
  double duration_s_ = 0;
};

// kMaxStandstillCycles (settings.h), the longest standstill window: its poses are kept inline
// in ControlledStop (32 kB), so the real-time path never allocates whatever the window.

/// Configuration of a controlled stop (set-up; validated by ControlledStop's constructor).
struct StopConfig {
  int category = 1;  ///< IEC 60204-1 stop category: 1 (then power off) or 2 (hold, power on)
  // Defaults sized so that the fastest thesis motion (the Delta's pick-and-place, 1.18 m/s)
  // stops within ≈ 35 mm: the verified workspace boxes leave 20–50 mm around the trajectories,
  // and at 10 m/s² the same stop took 81 mm (measured, supervisor_test). Well within what the
  // actuators give at these speeds (the thesis trajectories use < 20 % of the effort limits).
  double max_deceleration = 30.0;           ///< m/s², per translation axis
  double max_jerk = 1500.0;                 ///< m/s³
  double max_angular_deceleration = 100.0;  ///< rad/s²
  double max_angular_jerk = 5000.0;         ///< rad/s³
  /// Standstill: the profile is at rest and, over the last `standstill_cycles` cycles (the
  /// window W = standstill_cycles·dt), the measured platform stayed inside a box whose diagonal
  /// is at most standstill_speed·W (and α inside standstill_angular_speed·W): its mean speed over
  /// any part of the window is below the threshold. Positions, not the measured velocity: a
  /// velocity differentiated from encoder counts flickers by a count per sample (a 20000-count
  /// Delta: ~60 mm/s spikes at 1 kHz while the platform jitters by microns), whereas a position
  /// window sees a count once; and the extent, unlike the displacement across the window, is
  /// not fooled by an oscillation whose period divides W.
  /// Defaults: a 50 ms window at 1 kHz (scale the cycles with the rate), i.e. a 0.5 mm box and
  /// 5 mrad, above the count-level jitter of the four robots' encoders at the platform (VELOCE
  /// reads α through its 0.06 m rack: one 20000-count arm step is ~1 mrad of α).
  double standstill_speed = 0.01;         ///< m/s, translation
  double standstill_angular_speed = 0.1;  ///< rad/s, α
  int standstill_cycles = 50;             ///< 2 … kMaxStandstillCycles
  /// overdue() turns true when standstill has not come this long after the predicted stopping
  /// time: the controlled stop failed and the caller must escalate to category 0.
  double standstill_timeout_s = 0.5;
  /// Registry name of the tracking law (controllers::law_names()). Computed torque by default:
  /// it feeds the profile's deceleration forward through the model, M(q)(q̈d + Kp e + Kd ė) +
  /// C q̇ + G [2.15], so the braking is commanded rather than waited for as an error, and it
  /// has no integrator or estimate to wind up while holding.
  std::string law = "computed_torque";
  /// The law's parameters; empty = controllers::starting_gains(robot, law).
  controllers::ParameterSet gains;

  StopLimits limits() const noexcept {
    return {max_deceleration, max_jerk, max_angular_deceleration, max_angular_jerk};
  }
};

enum class StopPhase {
  kIdle,          ///< not started (or reset): step() outputs zero
  kDecelerating,  ///< tracking the stop profile
  kHolding,       ///< category 2: standstill reached; holding the pose until reset()
  kDone,          ///< category 1: standstill reached; remove power (step() holds until then)
};

enum class [[nodiscard]] StopStatus{
    kOk,
    kNotStarted,        ///< step() while idle: effort zero
    kInvalidInput,      ///< wrong size or non-finite input: effort zero, nothing changed
    kMeasurementFault,  ///< forward geometry of the measured joints failed: effort zero
    /// The model cannot reach the profile's pose (the stop would leave the workspace or meet a
    /// singularity): the last reachable reference is held at rest. From start(): the FINAL pose
    /// is unreachable; the stop runs regardless (braking is still the best controlled action),
    /// the caller decides whether to escalate to category 0 at once.
    kReferenceFault,
};

/// What the drives need to run a stop's own feedback over a missed command (a torque + PD command,
/// sim/drive_command.h): the law's PD gains and the stop profile's joint reference now and a
/// horizon ahead. The profile is known to its end (at rest), so the reference ahead is exact, not
/// extrapolated: over a lost burst the drives keep braking along it, and hold at its end, instead
/// of holding a braking torque past standstill.
struct StopDriveLaw {
  JointVector kp, kd;                           ///< the law's drive_stiffness() / drive_damping()
  JointVector qd_dot, qd_ddot;                  ///< the reference's rate and acceleration now
  double horizon_s = 0;                         ///< H
  JointVector qd_delta_h, qd_dot_h, qd_ddot_h;  ///< q_d(t + H) − q_d(t), q̇_d and q̈_d at t + H
};

/// The supervisor's stopping controller: the robot's model, FK of the measured joints, the joint
/// reference of the stop profile (references::joint_reference) and a law from the controllers
/// registry, composed like sim::ControllerSide but without depending on pkm_sim (which carries
/// the simulated plant, no part of a safety function) and with what a stop needs: a warm start
/// from the measured pose at start(), a held reference when the profile becomes unreachable,
/// effort clamping, standstill detection.
///
/// How a process drives it, every cycle of period dt:
///   stop requested this cycle:  start(t, q, q̇, X, Ẋ, last applied effort, &Ẍ) — once
///   while phase() != kIdle:     step(t, q, q̇, effort) → send `effort` to the drives instead of
///                               the normal controller's; on a status other than kOk, or when
///                               overdue(t), escalate to category 0
///   phase() == kDone:           engage brakes / remove torque (step() holds the pose meanwhile)
///   phase() == kHolding:        keep stepping; reset() when the stop is acknowledged and the
///                               normal controller takes over (hand it the last effort)
class ControlledStop {
 public:
  /// Set-up (allocates): the law `config.law` on `model` (the controller's model, copied), the
  /// cycle `dt_s`. Throws std::invalid_argument for a bad category, limit, threshold or dt, and
  /// controllers::ParameterError for an unknown law or bad gains.
  ControlledStop(const robots::ParallelRobot& model, double dt_s, StopConfig config);
  ~ControlledStop();
  ControlledStop(const ControlledStop&) = delete;
  ControlledStop& operator=(const ControlledStop&) = delete;

  /// RT. Begins the stop at time `t_s` from the measured state: q, q̇ (joints), X (pose, the FK
  /// warm start; the profile starts at FK(q) so the law sees no position step), Ẋ, and — when
  /// known, e.g. the setpoint's Ẍ — the platform acceleration (nullptr: zero). The law is reset
  /// and handed `applied_effort` (the effort the drives apply now; empty: no hand-over), so the
  /// first step() returns it exactly (bumpless, Controller::hand_over). A second start()
  /// re-plans from the new state. kOk/kReferenceFault: phase() is kDecelerating; any other
  /// status changes nothing (a stop already running keeps running).
  StopStatus start(double t_s, const JointVector& q, const JointVector& q_dot,
                   const PoseVector& X_measured, const PoseVector& X_dot_measured,
                   const JointVector& applied_effort,
                   const PoseVector* X_ddot_measured = nullptr) noexcept;
  /// RT. One cycle at time `t_s` (same clock as start()): the clamped effort to apply. It is a
  /// valid command with kOk and kReferenceFault; zero with any other status.
  StopStatus step(double t_s, const JointVector& q, const JointVector& q_dot,
                  JointVector& effort_out) noexcept;
  /// RT. After a step(): its law's PD part and the profile's reference, now and `horizon_s`
  /// ahead, for the drives (see StopDriveLaw). False before the first step() or when the
  /// reference ahead is not reachable (then: a pure torque command).
  bool drive_law(double horizon_s, StopDriveLaw& out) noexcept;
  /// RT. Back to idle (the law too); the figures of the last stop are kept until start().
  void reset() noexcept;

  StopPhase phase() const noexcept { return phase_; }
  int category() const noexcept { return config_.category; }
  /// Standstill was reached (kHolding/kDone) and the last window is still inside its box: it
  /// keeps reporting the current state, e.g. false if a held platform is pushed away.
  bool standstill() const noexcept {
    return (phase_ == StopPhase::kHolding || phase_ == StopPhase::kDone) && still_;
  }
  /// Standstill has not been reached standstill_timeout_s after the predicted stopping time.
  bool overdue(double t_s) const noexcept;

  /// The last step() had to clamp an effort to the robot's limit.
  bool effort_clamped() const noexcept { return clamped_; }
  /// Cycles since start() in which some effort was clamped.
  int clamped_cycles() const noexcept { return clamped_cycles_; }

  const StopProfile& profile() const noexcept { return profile_; }
  double predicted_stopping_time_s() const noexcept { return profile_.stopping_time_s(); }
  double predicted_stopping_distance_m() const noexcept { return profile_.stopping_distance_m(); }
  double predicted_stopping_angle_rad() const noexcept { return profile_.stopping_angle_rad(); }
  /// From start() to confirmed standstill (what a caller removing power sees) [s]; negative
  /// until standstill.
  double actual_stopping_time_s() const noexcept { return actual_time_s_; }
  /// max |P − P(start)| of the measured platform (FK of q) from start() to standstill [m].
  double actual_stopping_distance_m() const noexcept { return actual_distance_m_; }
  /// max |α − α(start)| from start() to standstill [rad].
  double actual_stopping_angle_rad() const noexcept { return actual_angle_rad_; }
  /// Since standstill: max |P − P(standstill)| [m] and |α − α(standstill)| [rad] (the drift a
  /// safe-operating-stop monitor watches).
  double hold_drift_m() const noexcept { return drift_m_; }
  double hold_drift_rad() const noexcept { return drift_rad_; }

  /// The last step()'s profile sample, joint reference and measured kinematics.
  const trajectory::CartesianSample& setpoint() const noexcept { return setpoint_; }
  const references::JointReference& reference() const noexcept { return reference_; }
  const robots::Kinematics& measured() const noexcept { return measured_; }
  const controllers::Controller& law() const noexcept { return *law_; }
  const StopConfig& config() const noexcept { return config_; }

 private:
  /// A rate or displacement of the robot's axes in full (x, y, z, α), absent axes zero.
  Xyza to_xyza(const PoseVector& v) const noexcept;
  /// The pose X as (x, y, z, α) offsets from home.
  Xyza offset_of(const PoseVector& X) const noexcept { return to_xyza(X - model_.home_pose()); }
  /// Holds the last reachable reference at rest after the profile became unreachable.
  void hold_last_reference() noexcept;
  /// Standstill window, stopping and drift figures, phase change; after a good step.
  void supervise(double t_s) noexcept;
  /// The last standstill_cycles measured poses stay in their box (see StopConfig).
  bool window_still() const noexcept;

  robots::ParallelRobot model_;
  double dt_s_;
  StopConfig config_;
  std::unique_ptr<controllers::Controller> law_;
  JointVector effort_limits_;

  StopPhase phase_ = StopPhase::kIdle;
  StopProfile profile_;
  double t0_s_ = 0;
  PoseVector X_guess_, X_dot_previous_;
  trajectory::CartesianSample setpoint_;
  references::JointReference reference_, candidate_, ahead_;
  robots::Kinematics desired_, candidate_desired_, measured_, ahead_desired_;
  bool stepped_ = false;         // a step() since start(): the law's gains and reference are set
  bool reference_held_ = false;  // the profile became unreachable: its last reachable pose held
  bool clamped_ = false;
  int clamped_cycles_ = 0;

  // Ring of the last standstill_cycles measured poses (offsets from home).
  std::array<Xyza, kMaxStandstillCycles> window_;
  int window_size_ = 0, window_next_ = 0;
  bool still_ = false;
  Xyza start_offset_ = Xyza::Zero(), standstill_offset_ = Xyza::Zero();
  double actual_time_s_ = -1, actual_distance_m_ = 0, actual_angle_rad_ = 0;
  double drift_m_ = 0, drift_rad_ = 0;
};

}  // namespace pkm::supervisor
