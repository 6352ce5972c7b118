#pragma once
// The benchmarks run every law with the library's tested starting gains on the robot's thesis
// trajectory (timing does not depend on the values, but sim_bench needs a stable closed loop).
#include <string_view>

#include "pkm/controllers/starting_gains.h"
#include "pkm/references/joint_reference.h"
#include "pkm/robots/catalogue.h"

namespace pkm::bench {

inline const char* thesis_trajectory(std::string_view robot) {
  return references::thesis_trajectory_for(robot);
}

inline controllers::ParameterSet gains(std::string_view robot, std::string_view law) {
  return controllers::starting_gains(robots::make_robot(robot), law);
}

}  // namespace pkm::bench
