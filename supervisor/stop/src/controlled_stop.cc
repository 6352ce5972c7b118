#include "pkm/supervisor/controlled_stop.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "pkm/controllers/registry.h"
#include "pkm/controllers/starting_gains.h"

namespace pkm::supervisor {

using robots::GeometryStatus;

namespace {
bool positive_finite(double v) noexcept {
  return std::isfinite(v) && v > 0;
}
}  // namespace

bool StopLimits::valid() const noexcept {
  return positive_finite(max_deceleration) && positive_finite(max_jerk) &&
         positive_finite(max_angular_deceleration) && positive_finite(max_angular_jerk);
}

// --- StopProfile --------------------------------------------------------------------------------

StopProfile::AxisStop StopProfile::plan_axis(double x0, double v0, double a0, double D,
                                             double J) noexcept {
  // Time-optimal velocity change to (v, a) = (0, 0) under |a| ≤ D, |j| ≤ J (beyond an initial
  // |a0| > D, which is only brought down). First choose the side to brake on: ramping a0 to zero
  // at full jerk alone changes v by a0|a0|/(2J); if that leaves v on the side of v0 the braking
  // acceleration must oppose it (sign −), else the ramp already overshoots and must be undone
  // (sign +).
  const double v_after_ramp = v0 + a0 * std::abs(a0) / (2 * J);
  const double sign = v_after_ramp > 0 ? -1.0 : 1.0;
  // Normalised so that braking is a positive acceleration: the velocity must rise by `gain`.
  // By the choice of sign, gain ≥ an|an|/(2J), which makes every square root below real and
  // every duration non-negative (up to rounding, hence the max(0, ·)).
  const double an = sign * a0, gain = -sign * v0;
  double peak = D, plateau = 0, first_jerk = J;
  if (an <= D) {
    // Ramp an → peak (Δv = (peak² − an²)/2J), plateau, ramp peak → 0 (Δv = peak²/2J).
    const double without_plateau = (2 * D * D - an * an) / (2 * J);
    if (gain >= without_plateau)
      plateau = (gain - without_plateau) / D;
    else
      peak = std::sqrt(std::max(0.0, (2 * J * gain + an * an) / 2));  // triangular: peak < D
  } else {
    // Beyond the limit (a measured acceleration over D): first ramp down to D, then as above;
    // gain ≥ an²/2J here, so the plateau is never negative.
    first_jerk = -J;
    plateau = std::max(0.0, (gain - an * an / (2 * J)) / D);
  }
  AxisStop s;
  s.duration = {std::max(0.0, std::abs(peak - an) / J), plateau, peak / J};
  s.jerk = {sign * first_jerk, 0.0, -sign * J};
  s.knots[0] = {x0, v0, a0};
  for (int i = 0; i < 3; ++i) {  // exact constant-jerk integration of each segment
    const double T = s.duration[i], j = s.jerk[i];
    const Knot& k = s.knots[i];
    s.knots[i + 1] = {k.x + k.v * T + k.a * T * T / 2 + j * T * T * T / 6,
                      k.v + k.a * T + j * T * T / 2, k.a + j * T};
    s.total_s += T;
  }
  s.knots[3].v = 0;  // at rest by construction; remove the rounding residue
  s.knots[3].a = 0;
  return s;
}

StopProfile::Knot StopProfile::evaluate(const AxisStop& axis, double t) noexcept {
  if (!(t > 0)) return axis.knots[0];
  if (t >= axis.total_s) return axis.knots[3];  // exactly at rest, whatever the rounding below
  for (int i = 0; i < 3; ++i) {
    if (t < axis.duration[i]) {
      const Knot& k = axis.knots[i];
      const double j = axis.jerk[i];
      return {k.x + k.v * t + k.a * t * t / 2 + j * t * t * t / 6, k.v + k.a * t + j * t * t / 2,
              k.a + j * t};
    }
    t -= axis.duration[i];
  }
  return axis.knots[3];
}

double StopProfile::axis_excursion(const AxisStop& axis) noexcept {
  // |x(t) − x0| peaks at a segment boundary or where v changes sign inside a segment:
  // v(τ) = v + aτ + jτ²/2 = 0.
  const double x0 = axis.knots[0].x;
  double worst = 0;
  for (int i = 0; i < 3; ++i) {
    const Knot& k = axis.knots[i];
    const double T = axis.duration[i], j = axis.jerk[i];
    worst = std::max(worst, std::abs(axis.knots[i + 1].x - x0));
    std::array<double, 2> roots{-1, -1};
    if (j == 0) {
      if (k.a != 0) roots[0] = -k.v / k.a;
    } else if (const double disc = k.a * k.a - 2 * j * k.v; disc >= 0) {
      roots = {(-k.a + std::sqrt(disc)) / j, (-k.a - std::sqrt(disc)) / j};
    }
    for (double tau : roots)
      if (tau > 0 && tau < T)
        worst = std::max(
            worst, std::abs(k.x + k.v * tau + k.a * tau * tau / 2 + j * tau * tau * tau / 6 - x0));
  }
  return worst;
}

StopProfile::StopProfile(const Xyza& position, const Xyza& velocity, const Xyza& acceleration,
                         const StopLimits& limits) noexcept {
  origin_ = position.allFinite() ? position : Xyza::Zero();
  final_position_ = origin_;
  for (int a = 0; a < 4; ++a) axes_[a].knots.fill({origin_[a], 0, 0});
  valid_ =
      limits.valid() && position.allFinite() && velocity.allFinite() && acceleration.allFinite();
  if (!valid_) return;  // at rest where it is: the caller sees valid() false
  for (int a = 0; a < 4; ++a) {
    const bool rotation = a == 3;
    axes_[a] = plan_axis(position[a], velocity[a], acceleration[a],
                         rotation ? limits.max_angular_deceleration : limits.max_deceleration,
                         rotation ? limits.max_angular_jerk : limits.max_jerk);
    final_position_[a] = axes_[a].knots[3].x;
    excursion_[a] = axis_excursion(axes_[a]);
    duration_s_ = std::max(duration_s_, axes_[a].total_s);
  }
}

double StopProfile::axis_stopping_time_s(int axis) const noexcept {
  return axis >= 0 && axis < 4 ? axes_[axis].total_s : 0.0;
}

trajectory::CartesianSample StopProfile::sample(double time_since_stop_s) const noexcept {
  trajectory::CartesianSample out;
  out.time_s = time_since_stop_s;
  for (int a = 0; a < 4; ++a) {
    const Knot k = evaluate(axes_[a], time_since_stop_s);
    out.position[a] = k.x;
    out.velocity[a] = k.v;
    out.acceleration[a] = k.a;
  }
  return out;
}

// --- ControlledStop -----------------------------------------------------------------------------

ControlledStop::ControlledStop(const robots::ParallelRobot& model, double dt_s, StopConfig config)
    : model_(model), dt_s_(dt_s), config_(std::move(config)) {
  const auto fail = [&](const std::string& what) {
    throw std::invalid_argument("controlled stop on " + model_.name() + ": " + what);
  };
  if (config_.category != 1 && config_.category != 2)
    fail("category must be 1 or 2 (IEC 60204-1 controlled stops), got " +
         std::to_string(config_.category));
  if (!positive_finite(dt_s_)) fail("the cycle dt must be > 0 s");
  if (!config_.limits().valid())
    fail("max_deceleration, max_jerk, max_angular_deceleration and max_angular_jerk must be > 0");
  if (!positive_finite(config_.standstill_speed) ||
      !positive_finite(config_.standstill_angular_speed))
    fail("standstill_speed and standstill_angular_speed must be > 0");
  if (config_.standstill_cycles < 2 || config_.standstill_cycles > kMaxStandstillCycles)
    fail("standstill_cycles must be in 2 … " + std::to_string(kMaxStandstillCycles));
  if (!(config_.standstill_timeout_s >= 0) || !std::isfinite(config_.standstill_timeout_s))
    fail("standstill_timeout_s must be ≥ 0");
  const controllers::ParameterSet gains = config_.gains.values().empty()
                                              ? controllers::starting_gains(model_, config_.law)
                                              : config_.gains;
  law_ = controllers::make_controller(config_.law, model_, gains);
  effort_limits_ = model_.effort_limits();
  X_guess_ = model_.home_pose();
  X_dot_previous_ = PoseVector::Zero(model_.num_dof());
}

ControlledStop::~ControlledStop() = default;

Xyza ControlledStop::to_xyza(const PoseVector& v) const noexcept {
  Xyza out = Xyza::Zero();
  for (int a = 0; a < 4; ++a)
    if (const int j = model_.axis_index(static_cast<robots::Axis>(a)); j >= 0) out[a] = v[j];
  return out;
}

StopStatus ControlledStop::start(double t_s, const JointVector& q, const JointVector& q_dot,
                                 const PoseVector& X_measured, const PoseVector& X_dot_measured,
                                 const JointVector& applied_effort,
                                 const PoseVector* X_ddot_measured) noexcept {
  const int n = model_.num_actuators(), m = model_.num_dof();
  if (!std::isfinite(t_s) || q.size() != n || q_dot.size() != n || X_measured.size() != m ||
      X_dot_measured.size() != m || !q.allFinite() || !q_dot.allFinite() ||
      !X_measured.allFinite() || !X_dot_measured.allFinite() ||
      (X_ddot_measured && (X_ddot_measured->size() != m || !X_ddot_measured->allFinite())))
    return StopStatus::kInvalidInput;
  robots::Kinematics at_start;
  if (model_.try_kinematics_from_joints(q, q_dot, X_measured, at_start) != GeometryStatus::kOk)
    return StopStatus::kMeasurementFault;

  // The profile starts where the law will measure the platform (FK of q), so e(t0) = 0; the rate
  // is the caller's measured Ẋ (the same Jm⁺q̇ when it comes from these joints).
  const Xyza position = offset_of(at_start.X);
  const StopProfile profile(position, to_xyza(X_dot_measured),
                            X_ddot_measured ? to_xyza(*X_ddot_measured) : Xyza::Zero(),
                            config_.limits());
  // Its first sample is FK(q) itself, reachable unless the model contradicts its own FK.
  if (references::joint_reference(model_, profile.sample(0.0), candidate_, candidate_desired_) !=
      GeometryStatus::kOk)
    return StopStatus::kMeasurementFault;

  profile_ = profile;
  reference_ = candidate_;
  desired_ = candidate_desired_;
  setpoint_ = profile_.sample(0.0);
  setpoint_.time_s = t_s;
  measured_ = at_start;
  t0_s_ = t_s;
  phase_ = StopPhase::kDecelerating;
  stepped_ = false;
  reference_held_ = false;
  X_guess_ = at_start.X;
  X_dot_previous_ = at_start.X_dot;
  law_->reset();
  law_->hand_over(applied_effort);  // ignored when empty/ill-sized: no hand-over
  clamped_ = false;
  clamped_cycles_ = 0;
  window_size_ = window_next_ = 0;
  still_ = false;
  start_offset_ = standstill_offset_ = position;
  actual_time_s_ = -1;
  actual_distance_m_ = actual_angle_rad_ = drift_m_ = drift_rad_ = 0;

  // Early warning: a final pose the model cannot reach (the stop would leave the workspace).
  if (references::joint_reference(model_, profile_.sample(profile_.stopping_time_s()), candidate_,
                                  candidate_desired_) != GeometryStatus::kOk)
    return StopStatus::kReferenceFault;
  return StopStatus::kOk;
}

void ControlledStop::hold_last_reference() noexcept {
  // Hold the last reachable pose at rest: the law brakes towards it with its own gains.
  reference_held_ = true;
  reference_.X_dot.setZero();
  reference_.X_ddot.setZero();
  reference_.q_dot.setZero();
  reference_.q_ddot.setZero();
  // Reachable one sample ago, so this succeeds; if it did not, desired_ stays the last good one.
  (void)model_.try_kinematics_from_pose(reference_.X, reference_.X_dot, desired_);
  setpoint_.position = offset_of(reference_.X);
  setpoint_.velocity.setZero();
  setpoint_.acceleration.setZero();
}

StopStatus ControlledStop::step(double t_s, const JointVector& q, const JointVector& q_dot,
                                JointVector& effort_out) noexcept {
  const int n = model_.num_actuators();
  effort_out.setZero(n);
  clamped_ = false;
  if (phase_ == StopPhase::kIdle) return StopStatus::kNotStarted;
  if (!std::isfinite(t_s) || q.size() != n || q_dot.size() != n || !q.allFinite() ||
      !q_dot.allFinite())
    return StopStatus::kInvalidInput;

  StopStatus status = reference_held_ ? StopStatus::kReferenceFault : StopStatus::kOk;
  if (!reference_held_) {
    setpoint_ = profile_.sample(t_s - t0_s_);
    setpoint_.time_s = t_s;
    if (references::joint_reference(model_, setpoint_, candidate_, candidate_desired_) ==
        GeometryStatus::kOk) {
      reference_ = candidate_;
      desired_ = candidate_desired_;
    } else {  // latched: jumping back onto the profile later would be a step in the reference
      hold_last_reference();
      status = StopStatus::kReferenceFault;
    }
  }

  if (model_.try_kinematics_from_joints(q, q_dot, X_guess_, measured_) != GeometryStatus::kOk)
    return StopStatus::kMeasurementFault;
  // Warm start of the next cycle's FK: second-order (Adams–Bashforth) extrapolation, as
  // sim::ControllerSide does, so Newton usually converges in one iteration.
  X_guess_ = measured_.X + dt_s_ * (1.5 * measured_.X_dot - 0.5 * X_dot_previous_);
  X_dot_previous_ = measured_.X_dot;

  const controllers::ControlInput in{t_s, &q, &q_dot, &measured_, &reference_, &desired_};
  if (law_->step(in, dt_s_, effort_out) != controllers::StepResult::kOk) {
    effort_out.setZero(n);
    stepped_ = false;
    return StopStatus::kInvalidInput;
  }
  stepped_ = true;
  // Per-actuator clamp, as the drives would saturate anyway: the figures then describe what the
  // motors really get. (Scaling the whole vector instead would keep its direction but also cut
  // the gravity support that keeps the platform from sagging.)
  for (int i = 0; i < n; ++i) {
    const double clamped = std::clamp(effort_out[i], -effort_limits_[i], effort_limits_[i]);
    clamped_ |= clamped != effort_out[i];
    effort_out[i] = clamped;
  }
  clamped_cycles_ += clamped_ ? 1 : 0;
  supervise(t_s);
  return status;
}

bool ControlledStop::drive_law(double horizon_s, StopDriveLaw& out) noexcept {
  if (phase_ == StopPhase::kIdle || !stepped_ || !(horizon_s >= 0)) return false;
  out.kp = law_->drive_stiffness();
  out.kd = law_->drive_damping();
  out.qd_dot = reference_.q_dot;
  out.qd_ddot = reference_.q_ddot;
  out.horizon_s = horizon_s;
  if (horizon_s == 0) {  // none: the drives extrapolate from the rate and acceleration
    out.qd_delta_h.setZero(reference_.q.size());
    out.qd_dot_h.setZero(reference_.q.size());
    out.qd_ddot_h.setZero(reference_.q.size());
    return true;
  }
  if (reference_held_) {  // the profile left the workspace: its last reachable pose, at rest
    out.qd_delta_h.setZero(reference_.q.size());
    out.qd_dot_h.setZero(reference_.q.size());
    out.qd_ddot_h.setZero(reference_.q.size());
    return true;
  }
  trajectory::CartesianSample ahead = profile_.sample(setpoint_.time_s - t0_s_ + horizon_s);
  ahead.time_s = setpoint_.time_s + horizon_s;
  if (references::joint_reference(model_, ahead, ahead_, ahead_desired_) != GeometryStatus::kOk)
    return false;
  out.qd_delta_h = ahead_.q - reference_.q;
  out.qd_dot_h = ahead_.q_dot;
  out.qd_ddot_h = ahead_.q_ddot;
  return true;
}

bool ControlledStop::window_still() const noexcept {
  // A full pass over the window each cycle: bounded (≤ kMaxStandstillCycles poses, about a
  // microsecond at 1000) and simpler to verify than a sliding min/max.
  if (window_size_ < config_.standstill_cycles) return false;
  Xyza low = window_[0], high = window_[0];
  for (int i = 1; i < window_size_; ++i) {
    low = low.cwiseMin(window_[i]);
    high = high.cwiseMax(window_[i]);
  }
  const Xyza extent = high - low;
  // Mean speed over the window: N samples span (N − 1)·dt. The box's diagonal bounds the
  // translation, α's range the rotation.
  const double window_s = (config_.standstill_cycles - 1) * dt_s_;
  return extent.head<3>().norm() <= config_.standstill_speed * window_s &&
         extent[3] <= config_.standstill_angular_speed * window_s;
}

void ControlledStop::supervise(double t_s) noexcept {
  const Xyza here = offset_of(measured_.X);
  window_[window_next_] = here;
  window_next_ = (window_next_ + 1) % config_.standstill_cycles;
  window_size_ = std::min(window_size_ + 1, config_.standstill_cycles);
  still_ = window_still();
  if (phase_ == StopPhase::kDecelerating) {
    actual_distance_m_ = std::max(actual_distance_m_, (here - start_offset_).head<3>().norm());
    actual_angle_rad_ = std::max(actual_angle_rad_, std::abs(here[3] - start_offset_[3]));
    const bool profile_at_rest = reference_held_ || t_s - t0_s_ >= profile_.stopping_time_s();
    if (profile_at_rest && still_) {
      phase_ = config_.category == 1 ? StopPhase::kDone : StopPhase::kHolding;
      actual_time_s_ = t_s - t0_s_;
      standstill_offset_ = here;
    }
  } else {
    drift_m_ = std::max(drift_m_, (here - standstill_offset_).head<3>().norm());
    drift_rad_ = std::max(drift_rad_, std::abs(here[3] - standstill_offset_[3]));
  }
}

bool ControlledStop::overdue(double t_s) const noexcept {
  return phase_ == StopPhase::kDecelerating &&
         t_s - t0_s_ > profile_.stopping_time_s() + config_.standstill_timeout_s;
}

void ControlledStop::reset() noexcept {
  phase_ = StopPhase::kIdle;
  stepped_ = false;
  reference_held_ = false;
  window_size_ = window_next_ = 0;
  still_ = false;
  clamped_ = false;
  law_->reset();
}

}  // namespace pkm::supervisor
