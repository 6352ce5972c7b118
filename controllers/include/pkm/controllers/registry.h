#pragma once
// Creates a law by name from its parameters and the controller's robot model.
#include <memory>
#include <string_view>
#include <vector>

#include "pkm/controllers/controller.h"
#include "pkm/controllers/parameters.h"

namespace pkm::controllers {

/// Every registered law, in the order of spec §4.
std::vector<std::string_view> law_names();

/// The law `law` configured from `parameters` on `model` (copied: the law owns its model).
/// Throws ParameterError naming the law and parameter for missing/ill-sized/unknown parameters,
/// and for an unknown law, listing the valid names.
std::unique_ptr<Controller> make_controller(std::string_view law,
                                            const robots::ParallelRobot& model,
                                            const ParameterSet& parameters);

}  // namespace pkm::controllers
