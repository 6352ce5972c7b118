#pragma once
// Creates a law by name from its parameters and the controller's robot model.
#include <filesystem>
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

/// The same for a law of the plugin at `plugin` (plugin_loader.h; empty: a built-in law). Throws
/// PluginError naming the file when it cannot be loaded, does not export `law`, its constructor
/// throws or it makes a law for another number of actuators; ParameterError as above.
std::unique_ptr<Controller> make_controller(std::string_view law,
                                            const robots::ParallelRobot& model,
                                            const ParameterSet& parameters,
                                            const std::filesystem::path& plugin);

}  // namespace pkm::controllers
