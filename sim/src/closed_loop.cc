#include "pkm/sim/closed_loop.h"

#include <cmath>

#include "pkm/references/joint_reference.h"

namespace pkm::sim {

ClosedLoop::ClosedLoop(robots::PlantDynamics plant,
                       std::unique_ptr<controllers::Controller> controller,
                       std::unique_ptr<trajectory::Trajectory> trajectory, double rate_hz,
                       SensorActuatorRealism realism, std::vector<PayloadEvent> payload_events)
    : plant_(std::move(plant)),
      controller_(std::move(controller)),
      trajectory_(std::move(trajectory)),
      rate_hz_(rate_hz),
      realism_(realism),
      payload_events_(std::move(payload_events)) {
  if (!controller_ || !trajectory_)
    throw std::invalid_argument("ClosedLoop: controller and trajectory are required");
  if (controller_->num_actuators() != plant_.robot().num_actuators())
    throw std::invalid_argument("ClosedLoop: controller for " + controller_->model().name() +
                                " cannot drive plant " + plant_.robot().name());
  if (!(rate_hz_ > 0)) throw std::invalid_argument("ClosedLoop: rate must be > 0");
}

RunResult ClosedLoop::run(const std::function<void(const Sample&)>& on_sample) {
  const auto& robot = plant_.robot();        // the plant's (true) geometry
  const auto& model = controller_->model();  // the controller's model
  const int n = robot.num_actuators(), m = robot.num_dof();
  const double dt = 1.0 / rate_hz_;
  const JointVector limits = robot.effort_limits();
  std::mt19937_64 rng(realism_.seed);
  std::normal_distribution<double> noise(0.0, 1.0);

  references::JointReference ref, ref_plant;
  robots::Kinematics k_desired, k_measured, k_plant_desired;
  robots::PlantEvaluation at_state;  // the plant at the current state: measured, then RK4 stage 1
  const robots::Kinematics& k_true = at_state.k;
  const bool same_geometry = robots::same_geometry(robot.description(), model.description());
  auto start = trajectory_->sample(0.0);
  if (auto s = references::joint_reference(robot, start, ref, k_plant_desired);
      s != robots::GeometryStatus::kOk)
    throw std::runtime_error("ClosedLoop: start pose is " + std::string(robots::to_string(s)));
  robots::PlantState state{ref.X, PoseVector::Zero(m)};
  controller_->reset();

  JointVector q_meas_prev = ref.q, q_dot_filtered = JointVector::Zero(n);
  JointVector effort = JointVector::Zero(n), applied = JointVector::Zero(n),
              pending = JointVector::Zero(n);
  PoseVector X_guess = state.X, X_dot_prev = PoseVector::Zero(m);
  const double alpha = realism_.velocity_filter_hz > 0
                           ? 1.0 - std::exp(-2.0 * M_PI * realism_.velocity_filter_hz * dt)
                           : 1.0;
  RunResult result;
  result.max_abs_effort = JointVector::Zero(n);
  double sum_t = 0, sum_r = 0, sum_j = 0, sum_int = 0;
  int saturated = 0;
  std::size_t next_event = 0;
  const int steps = static_cast<int>(std::floor(trajectory_->duration_s() * rate_hz_ + 1e-9));
  for (int k = 0; k <= steps; ++k) {
    const double t = k * dt;
    while (next_event < payload_events_.size() && payload_events_[next_event].time_s <= t) {
      plant_.set_payload(payload_events_[next_event].mass_kg,
                         payload_events_[next_event].inertia_kgm2);
      ++next_event;
    }
    // --- measure -------------------------------------------------------------------------
    if (plant_.evaluate(state, at_state, robot.is_redundant()) != robots::GeometryStatus::kOk) {
      result.plant_fault = true;
      result.fault = "plant state left the workspace at t = " + std::to_string(t) + " s";
      break;
    }
    JointVector q_meas = k_true.q;
    if (realism_.encoder_counts_per_unit > 0)
      q_meas = (q_meas * realism_.encoder_counts_per_unit).array().round() /
               realism_.encoder_counts_per_unit;
    if (realism_.position_noise_std > 0)
      for (int i = 0; i < n; ++i) q_meas[i] += realism_.position_noise_std * noise(rng);
    JointVector q_dot_meas = k_true.q_dot;
    if (realism_.velocity_filter_hz > 0) {
      const JointVector raw =
          k == 0 ? JointVector::Zero(n) : JointVector((q_meas - q_meas_prev) / dt);
      q_dot_filtered += alpha * (raw - q_dot_filtered);
      q_dot_meas = q_dot_filtered;
    }
    q_meas_prev = q_meas;
    // --- reference and control -------------------------------------------------------------
    const auto sample = trajectory_->sample(t);
    (void)references::joint_reference(model, sample, ref, k_desired);
    if (model.try_kinematics_from_joints(q_meas, q_dot_meas, X_guess, k_measured) !=
        robots::GeometryStatus::kOk) {
      result.plant_fault = true;
      result.fault =
          "forward geometry of the measured joints failed at t = " + std::to_string(t) + " s";
      break;
    }
    // Warm start for the next sample's FK: second-order (Adams–Bashforth) extrapolation, so
    // Newton usually converges in one step.
    X_guess = k_measured.X + dt * (k == 0 ? k_measured.X_dot
                                          : PoseVector(1.5 * k_measured.X_dot - 0.5 * X_dot_prev));
    X_dot_prev = k_measured.X_dot;
    controllers::ControlInput in{t, &q_meas, &q_dot_meas, &k_measured, &ref, &k_desired};
    if (controller_->step(in, dt, effort) != controllers::StepResult::kOk) effort.setZero(n);
    // --- actuate -----------------------------------------------------------------------------
    JointVector command = effort;
    bool clipped = false;
    if (realism_.saturate)
      for (int i = 0; i < n; ++i) {
        const double c = std::clamp(command[i], -limits[i], limits[i]);
        clipped |= c != command[i];
        command[i] = c;
      }
    saturated += clipped;
    if (realism_.one_sample_delay) {
      applied = pending;
      pending = command;
    } else {
      applied = command;
    }
    // --- metrics (true plant vs desired, both in the plant's frame) -------------------------
    if (same_geometry)
      ref_plant = ref;
    else
      (void)references::joint_reference(robot, sample, ref_plant, k_plant_desired);
    const PoseVector eX = ref_plant.X - state.X;
    for (int j = 0; j < m; ++j) {
      if (robot.description().axes[j] == robots::Axis::kAlpha)
        sum_r += std::pow(eX[j] * 180.0 / M_PI, 2);
      else
        sum_t += std::pow(eX[j] * 1e3, 2);
    }
    for (int i = 0; i < n; ++i) {
      const double scale =
          robot.description().chains[i].kind == robots::ActuatorKind::kRotary ? 180.0 / M_PI : 1e3;
      sum_j += std::pow((ref_plant.q[i] - k_true.q[i]) * scale, 2);
    }
    if (robot.is_redundant()) {
      JointMatrix R;
      robot.internal_force_projector(k_true, R);
      sum_int += (applied - R * applied).squaredNorm();
    }
    result.max_abs_effort = result.max_abs_effort.cwiseMax(applied.cwiseAbs());
    ++result.samples;
    if (on_sample) on_sample(Sample{t, ref_plant.X, state.X, ref_plant.q, k_true.q, applied});
    // --- integrate ---------------------------------------------------------------------------
    if (k == steps) break;
    if (auto s = plant_.step(state, applied, dt, &at_state); s != robots::GeometryStatus::kOk) {
      result.plant_fault = true;
      result.fault = "plant integration: " + std::string(robots::to_string(s)) +
                     " at t = " + std::to_string(t) + " s";
      break;
    }
  }
  const double N = std::max(1, result.samples);
  result.rmse_translation_mm = std::sqrt(sum_t / N);
  result.rmse_rotation_deg = std::sqrt(sum_r / N);
  result.rmse_joint = std::sqrt(sum_j / N);
  result.rms_internal_force = std::sqrt(sum_int / N);
  result.saturated_fraction = saturated / N;
  result.final_diagnostics.assign(controller_->diagnostics().begin(),
                                  controller_->diagnostics().end());
  return result;
}

}  // namespace pkm::sim
