#pragma once
// In-process closed loop: trajectory → controller → (saturation, delay) → simulated plant →
// (quantisation, noise, filtered differentiation) → controller. The reference the distributed
// graph must reproduce. Deterministic: every random source is seeded.
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "pkm/sim/loop_parts.h"

namespace pkm::sim {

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
