#include "pkm/sim/loop_parts.h"
#include <limits>

#include <algorithm>
#include <cmath>

namespace pkm::sim {

using robots::GeometryStatus;

PlantSide::PlantSide(robots::PlantDynamics plant, SensorActuatorRealism realism,
                     std::vector<PayloadEvent> payload_events, const PoseVector& start_pose,
                     double dt)
    : plant_(std::move(plant)),
      realism_(realism),
      events_(std::move(payload_events)),
      dt_(dt),
      state_{start_pose, PoseVector::Zero(start_pose.size())},
      rng_(realism.seed) {
  const int n = plant_.robot().num_actuators();
  if (realism_.velocity_filter_hz > 0)
    filter_alpha_ = 1.0 - std::exp(-2.0 * M_PI * realism_.velocity_filter_hz * dt_);
  q_previous_ = JointVector::Zero(n);
  q_dot_filtered_ = JointVector::Zero(n);
  pending_ = JointVector::Zero(n);
  limits_ = plant_.robot().effort_limits();
}

CommandLoss::CommandLoss(const CommandLossSpec& spec, double dt)
    : spec_(spec),
      burst_period_(spec.burst_cycles > 0 && spec.burst_every_s > 0
                        ? std::max<long long>(1, std::llround(spec.burst_every_s / dt))
                        : 0),
      rng_(spec.seed),
      delay_rng_(spec.seed ^ 0x9e3779b97f4a7c15ULL) {}

CommandFate CommandLoss::fate(long long k) noexcept {
  bool lost = false;
  if (spec_.drop_probability > 0) lost = uniform_(rng_) < spec_.drop_probability;  // drawn always
  if (burst_period_ > 0 && k >= burst_period_ && k % burst_period_ < spec_.burst_cycles)
    lost = true;
  bool delayed = false;
  if (spec_.delay_cycles > 0 && spec_.delay_probability > 0)  // drawn always, too
    delayed = uniform_(delay_rng_) < spec_.delay_probability;
  lost_ += lost;
  delayed_ += delayed && !lost;
  return lost ? CommandFate::kLost : delayed ? CommandFate::kDelayed : CommandFate::kOnTime;
}

GeometryStatus PlantSide::measure(double t, JointVector& q, JointVector& q_dot) noexcept {
  while (next_event_ < events_.size() && events_[next_event_].time_s <= t) {
    plant_.set_payload(events_[next_event_].mass_kg, events_[next_event_].inertia_kgm2);
    ++next_event_;
  }
  // Jm⁺ only where the metrics need R (redundant robots).
  if (auto s = plant_.evaluate(state_, at_state_, plant_.robot().is_redundant());
      s != GeometryStatus::kOk)
    return s;
  const int n = plant_.robot().num_actuators();
  q = at_state_.k.q;
  if (realism_.encoder_counts_per_unit > 0)  // encoder quantisation
    q = (q * realism_.encoder_counts_per_unit).array().round() / realism_.encoder_counts_per_unit;
  if (realism_.position_noise_std > 0)
    for (int i = 0; i < n; ++i) q[i] += realism_.position_noise_std * noise_(rng_);
  q_dot = at_state_.k.q_dot;
  if (realism_.velocity_filter_hz > 0) {  // what drives give: filtered differentiation
    const JointVector raw = first_ ? JointVector::Zero(n) : JointVector((q - q_previous_) / dt_);
    q_dot_filtered_ += filter_alpha_ * (raw - q_dot_filtered_);
    q_dot = q_dot_filtered_;
  }
  q_previous_ = q;
  first_ = false;
  return GeometryStatus::kOk;
}

void PlantSide::actuate(const JointVector& command, JointVector& applied, bool& clipped) noexcept {
  JointVector effort = command;
  clipped = false;
  if (realism_.saturate)
    for (int i = 0; i < effort.size(); ++i) {
      const double c = std::clamp(effort[i], -limits_[i], limits_[i]);
      clipped |= c != effort[i];
      effort[i] = c;
    }
  if (realism_.one_sample_delay) {
    applied = pending_;
    pending_ = effort;
  } else {
    applied = effort;
  }
}

GeometryStatus PlantSide::integrate(const JointVector& applied) noexcept {
  return plant_.step(state_, applied, dt_, &at_state_);  // RK4 stage 1 = the measured state
}

ControllerSide::ControllerSide(std::unique_ptr<controllers::Controller> law, double dt)
    : law_(std::move(law)), dt_(dt) {
  law_->reset();
}

GeometryStatus ControllerSide::step(double t, const JointVector& q, const JointVector& q_dot,
                                    const trajectory::CartesianSample& setpoint,
                                    const DriveFeedback& drives, JointVector& effort) noexcept {
  const auto& model = law_->model();
  effort.setZero(model.num_actuators());
  horizon_s_ = 0.0;
  (void)references::joint_reference(model, setpoint, reference_, desired_);
  if (first_) X_guess_ = reference_.X;  // the loop starts on its reference
  if (auto s = model.try_kinematics_from_joints(q, q_dot, X_guess_, measured_);
      s != GeometryStatus::kOk)
    return s;
  // Warm start for the next sample's FK: second-order (Adams–Bashforth) extrapolation, so
  // Newton usually converges in one step.
  X_guess_ =
      measured_.X +
      dt_ * (first_ ? measured_.X_dot : PoseVector(1.5 * measured_.X_dot - 0.5 * X_dot_previous_));
  X_dot_previous_ = measured_.X_dot;
  first_ = false;
  // A held command: the drives applied an older one (extrapolated); the law continues from it.
  const controllers::ControlInput in{
      t, &q, &q_dot, &measured_, &reference_, &desired_, drives.applied_as_computed()};
  if (law_->step(in, dt_, effort) != controllers::StepResult::kOk)
    effort.setZero(model.num_actuators());
  return GeometryStatus::kOk;
}

GeometryStatus ControllerSide::look_ahead(const trajectory::CartesianSample& ahead,
                                          double horizon_s) noexcept {
  horizon_s_ = 0.0;
  const auto s = references::joint_reference(law_->model(), ahead, ahead_, ahead_kinematics_);
  if (s == GeometryStatus::kOk && horizon_s > 0 && ahead_.q.allFinite() &&
      ahead_.q_dot.allFinite() && ahead_.q_ddot.allFinite())
    horizon_s_ = horizon_s;
  return s;
}

void ControllerSide::drive_command(const JointVector& q, const JointVector& q_dot,
                                   const JointVector& effort, bool torque_only,
                                   TorquePdCommand& c) const noexcept {
  c.tau = effort;
  c.q_at = q;
  c.q_dot_at = q_dot;
  c.qd_dot = reference_.q_dot;
  c.qd_ddot = reference_.q_ddot;
  if (torque_only) {
    c.kp.setZero(effort.size());
    c.kd.setZero(effort.size());
  } else {
    c.kp = law_->drive_stiffness();
    c.kd = law_->drive_damping();
  }
  c.horizon_s = horizon_s_;
  if (horizon_s_ > 0) {
    c.qd_delta_h = ahead_.q - reference_.q;
    c.qd_dot_h = ahead_.q_dot;
    c.qd_ddot_h = ahead_.q_ddot;
  } else {
    c.qd_delta_h.setZero(effort.size());
    c.qd_dot_h.setZero(effort.size());
    c.qd_ddot_h.setZero(effort.size());
  }
  c.tau_min.setConstant(effort.size(), -std::numeric_limits<double>::infinity());
  c.tau_max.setConstant(effort.size(), std::numeric_limits<double>::infinity());
}

TrackingMetrics::TrackingMetrics(const robots::ParallelRobot& plant_robot)
    : robot_(plant_robot), max_abs_effort_(JointVector::Zero(plant_robot.num_actuators())) {}

void TrackingMetrics::add(const trajectory::CartesianSample& setpoint,
                          const robots::PlantState& state, const robots::Kinematics& truth,
                          const JointVector& applied, bool clipped,
                          const references::JointReference* reference, Sample* sample) noexcept {
  if (!reference) {
    (void)references::joint_reference(robot_, setpoint, reference_, desired_);
    reference = &reference_;
  }
  const auto& d = robot_.description();
  const PoseVector eX = reference->X - state.X;
  for (int j = 0; j < eX.size(); ++j) {
    if (d.axes[j] == robots::Axis::kAlpha)
      sum_r_ += std::pow(eX[j] * 180.0 / M_PI, 2);  // [5.8] in degrees
    else
      sum_t_ += std::pow(eX[j] * 1e3, 2);  // [5.7] in mm
  }
  for (int i = 0; i < applied.size(); ++i) {
    const double scale = d.chains[i].kind == robots::ActuatorKind::kRotary ? 180.0 / M_PI : 1e3;
    sum_j_ += std::pow((reference->q[i] - truth.q[i]) * scale, 2);  // [5.9]
  }
  if (robot_.is_redundant()) {
    JointMatrix R;
    robot_.internal_force_projector(truth, R);
    sum_internal_ += (applied - R * applied).squaredNorm();
  }
  max_abs_effort_ = max_abs_effort_.cwiseMax(applied.cwiseAbs());
  saturated_ += clipped;
  ++samples_;
  if (sample)
    *sample = Sample{setpoint.time_s, reference->X, state.X, reference->q, truth.q, applied};
}

RunResult TrackingMetrics::result() const {
  RunResult r;
  const double N = std::max(1, samples_);
  r.samples = samples_;
  r.rmse_translation_mm = std::sqrt(sum_t_ / N);
  r.rmse_rotation_deg = std::sqrt(sum_r_ / N);
  r.rmse_joint = std::sqrt(sum_j_ / N);
  r.rms_internal_force = std::sqrt(sum_internal_ / N);
  r.saturated_fraction = saturated_ / N;
  r.max_abs_effort = max_abs_effort_;
  return r;
}

}  // namespace pkm::sim
