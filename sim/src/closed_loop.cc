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

namespace {

// Lost commands (the scenario's loss model): the drives run the last command that came, at its
// age, on their own measurement (torque + PD, sim/drive_command.h), as plant_server's do.
struct LinkedCommand {
  CommandLink<TorquePdCommand> link;
  TorquePdCommand command;  // what the drives run
  long long age = 0;        // cycles since its state
  /// The command computed for state k, through the link; true when it was lost.
  bool take(long long k, TorquePdCommand& sent) {  // the link may hand back a delayed one
    const auto taken = link.take(k, k, /*answered=*/true, /*late=*/false, sent);
    if (!taken.applied()) return ++age, true;  // the command computed is not the one applied
    command = sent;
    age = taken.age;
    return false;
  }
};

}  // namespace

RunResult ClosedLoop::run(const std::function<void(const Sample&)>& on_sample) {
  if (!controller_) throw std::logic_error("ClosedLoop::run: a loop runs once");
  const auto& robot = plant_.robot();        // the plant's (true) geometry
  const auto& model = controller_->model();  // the controller's model
  const double dt = 1.0 / rate_hz_;
  // The plant starts at rest on the trajectory's first point.
  references::JointReference start;
  robots::Kinematics k_start;
  if (auto s = references::joint_reference(robot, trajectory_->sample(0.0), start, k_start);
      s != robots::GeometryStatus::kOk)
    throw std::runtime_error("ClosedLoop: start pose is " + std::string(robots::to_string(s)));
  PlantSide plant_side(plant_, realism_, payload_events_, start.X, dt);
  ControllerSide controller_side(std::move(controller_), dt);
  TrackingMetrics metrics(plant_side.plant().robot());
  const bool same_geometry = robots::same_geometry(robot.description(), model.description());

  LinkedCommand linked{CommandLink<TorquePdCommand>(realism_.command_loss, dt), {}, 0};
  TorquePdCommand sent;
  JointVector q, q_dot, effort, drive_out, applied;
  DriveFeedback drives;  // what became of the previous cycle's command
  bool clipped = false;
  RunResult fault;
  const int steps = static_cast<int>(std::floor(trajectory_->duration_s() * rate_hz_ + 1e-9));
  Sample sample;
  const int horizon_cycles =
      realism_.torque_pd ? static_cast<int>(std::lround(realism_.reference_horizon_s * rate_hz_))
                         : 0;
  for (int k = 0; k <= steps; ++k) {
    const double t = k * dt;
    if (plant_side.measure(t, q, q_dot) != robots::GeometryStatus::kOk) {
      fault.plant_fault = true;
      fault.fault = "plant state left the workspace at t = " + std::to_string(t) + " s";
      break;
    }
    const auto setpoint = trajectory_->sample(t);
    if (controller_side.step(t, q, q_dot, setpoint, drives, effort) !=
        robots::GeometryStatus::kOk) {
      fault.plant_fault = true;
      fault.fault =
          "forward geometry of the measured joints failed at t = " + std::to_string(t) + " s";
      break;
    }
    // The reference a horizon ahead, while the trajectory lasts (as the controller node has it
    // in its buffer of streamed setpoints).
    if (horizon_cycles > 0 && k + horizon_cycles <= steps)
      (void)controller_side.look_ahead(trajectory_->sample((k + horizon_cycles) * dt),
                                       horizon_cycles * dt);
    // The command for this state, through the link (lost, delayed, or on time).
    controller_side.drive_command(q, q_dot, effort, !realism_.torque_pd, sent);
    const bool lost = linked.take(k, sent);
    (void)drive_effort(linked.command, q, q_dot, static_cast<double>(linked.age) * dt, drive_out);
    plant_side.actuate(drive_out, applied, clipped);
    drives = {lost, clipped, &applied};
    metrics.add(setpoint, plant_side.state(), plant_side.truth(), applied, clipped,
                same_geometry ? &controller_side.reference() : nullptr,
                on_sample ? &sample : nullptr);
    if (on_sample) on_sample(sample);
    if (k == steps) break;
    if (auto s = plant_side.integrate(applied); s != robots::GeometryStatus::kOk) {
      fault.plant_fault = true;
      fault.fault = "plant integration: " + std::string(robots::to_string(s)) +
                    " at t = " + std::to_string(t) + " s";
      break;
    }
  }
  RunResult result = metrics.result();
  result.plant_fault = fault.plant_fault;
  result.fault = fault.fault;
  const auto diagnostics = controller_side.law().diagnostics();
  result.final_diagnostics.assign(diagnostics.begin(), diagnostics.end());
  controller_ = nullptr;  // consumed: a ClosedLoop runs once
  return result;
}

}  // namespace pkm::sim
