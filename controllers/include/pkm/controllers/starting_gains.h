#pragma once
// Starting gains for every law on every robot: a tuning that keeps each closed loop stable on
// its thesis trajectory against the realistic plant (tested in sim/test/closed_loop_test.cc),
// from which a user tunes further. Scenario files carry the experiments' own gains.
#include <string_view>

#include "pkm/controllers/parameters.h"

namespace pkm::controllers {

/// Chosen by joint-space bandwidth ω (15 Hz; 25 Hz on VELOCE): kp ≈ I ω², kd ≈ 2 ζ ω I with the
/// robot's lumped actuator-side inertia I; the L1 laws from Tables 7.1 / 7.4 where they apply.
/// Unknown robot or law names give the PD pair (the registry rejects unknown laws).
ParameterSet starting_gains(std::string_view robot, std::string_view law);

}  // namespace pkm::controllers
