#pragma once
// Factories of the laws, one per registry name (registry.cc holds the table).
#include <memory>

#include "pkm/controllers/controller.h"
#include "pkm/controllers/parameters.h"

namespace pkm::controllers {

using LawFactory = std::unique_ptr<Controller> (*)(const robots::ParallelRobot&,
                                                   const ParameterReader&);

// baselines.cc — spec §4.1
std::unique_ptr<Controller> make_pd(const robots::ParallelRobot&, const ParameterReader&);
std::unique_ptr<Controller> make_pd_gravity(const robots::ParallelRobot&, const ParameterReader&);
std::unique_ptr<Controller> make_pd_feedforward(const robots::ParallelRobot&,
                                                const ParameterReader&);
std::unique_ptr<Controller> make_augmented_pd(const robots::ParallelRobot&, const ParameterReader&);
std::unique_ptr<Controller> make_computed_torque(const robots::ParallelRobot&,
                                                 const ParameterReader&);
// dcal.cc — §4.2, §4.3
std::unique_ptr<Controller> make_dcal(const robots::ParallelRobot&, const ParameterReader&);
std::unique_ptr<Controller> make_nonlinear_gain_dcal(const robots::ParallelRobot&,
                                                     const ParameterReader&);
// rise.cc — §4.4, §4.5
std::unique_ptr<Controller> make_rise(const robots::ParallelRobot&, const ParameterReader&);
std::unique_ptr<Controller> make_rise_nominal_ff(const robots::ParallelRobot&,
                                                 const ParameterReader&);
std::unique_ptr<Controller> make_adaptive_rise(const robots::ParallelRobot&,
                                               const ParameterReader&);

}  // namespace pkm::controllers
