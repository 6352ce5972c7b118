#pragma once
// Starting gains for every law on any robot: a tuning that keeps each closed loop stable on
// its thesis trajectory against the realistic plant (tested in sim/test/closed_loop_test.cc),
// from which a user tunes further. Scenario files carry the experiments' own gains.
#include <string_view>

#include "pkm/controllers/parameters.h"
#include "pkm/robots/parallel_robot.h"

namespace pkm::controllers {

/// Chosen by joint-space bandwidth ω (the robot's tuning.bandwidth_hz, default 15 Hz): kp ≈ I ω²,
/// kd ≈ 2 ζ ω I with the robot's reference actuator-side inertia I (its tuning, else the largest
/// diagonal entry of its mass matrix at home); the L1 laws from the robot's tuning.l1 (Tables
/// 7.1 / 7.4 for the thesis robots), else from the PD pair. Every number comes from the robot's
/// own description. An unknown law gives the PD pair (the registry rejects unknown laws).
ParameterSet starting_gains(const robots::ParallelRobot& robot, std::string_view law);

}  // namespace pkm::controllers
