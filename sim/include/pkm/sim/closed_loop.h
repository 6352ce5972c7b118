#pragma once
// In-process closed loop: trajectory → controller → (saturation, delay) → simulated plant →
// (quantisation, noise, filtered differentiation) → controller. The reference the distributed
// graph must reproduce. Deterministic: every random source is seeded.
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "pkm/controllers/controller.h"
#include "pkm/robots/plant_dynamics.h"
#include "pkm/trajectory/trajectory.h"

namespace pkm::sim {

/// What real drives and sensors do that the ideal plant does not. All off by default.
struct SensorActuatorRealism {
  double encoder_counts_per_unit = 0.0;  ///< counts per rad (rotary) or per m (linear); 0 = ideal
  double position_noise_std = 0.0;       ///< added to the quantised position (rad or m)
  /// Velocity from the backward difference of the measured position, low-passed with this
  /// cut-off (Hz); 0 = the true joint rate is measured.
  double velocity_filter_hz = 0.0;
  bool saturate = true;           ///< clip efforts at the actuator limits
  bool one_sample_delay = false;  ///< the effort computed at k is applied during k+1
  std::uint64_t seed = 1;
};

struct PayloadEvent {
  double time_s = 0.0;
  double mass_kg = 0.0;
  double inertia_kgm2 = 0.0;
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

class ClosedLoop {
 public:
  ClosedLoop(robots::PlantDynamics plant, std::unique_ptr<controllers::Controller> controller,
             std::unique_ptr<trajectory::Trajectory> trajectory, double rate_hz,
             SensorActuatorRealism realism = {}, std::vector<PayloadEvent> payload_events = {});

  /// Runs the whole trajectory; `on_sample` (optional) sees every sample (for CSV output).
  RunResult run(const std::function<void(const Sample&)>& on_sample = {});

 private:
  robots::PlantDynamics plant_;
  std::unique_ptr<controllers::Controller> controller_;
  std::unique_ptr<trajectory::Trajectory> trajectory_;
  double rate_hz_;
  SensorActuatorRealism realism_;
  std::vector<PayloadEvent> payload_events_;
};

}  // namespace pkm::sim
