#pragma once
// The supervisor's part of a graph file turned into SupervisorCore's configuration: the limits
// (supervisor/limits), the controlled stops (supervisor/stop), the stop category of each tripped
// check, the watchdog and the hand-over. The graph loader has validated sizes, signs and the
// safety-relevant settings already (it fails closed, with file:line:column); the libraries
// validate again (their constructors throw naming the field).
#include "pkm/scenarios/graph.h"
#include "pkm/supervisor/supervisor_core.h"

namespace pkm::supervisor {

/// `robot_id`, `samples`, `dt`: the cell's, as cell::Node derives them from the graph.
SupervisorConfig make_supervisor_config(const scenarios::Graph& graph,
                                        const robots::ParallelRobot& robot, std::uint64_t robot_id,
                                        std::int64_t samples, double dt);

}  // namespace pkm::supervisor
