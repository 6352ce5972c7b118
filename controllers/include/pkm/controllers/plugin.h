#pragma once
// One's own control law, outside the project: a shared library built against the installed
// package (find_package(pkm_cell), target pkm::pkm_controllers) exports its laws by name through
// one entry point, which this header writes:
//
//   class MyPd final : public pkm::controllers::Controller { … };   // compute(), reset_state()
//   std::unique_ptr<pkm::controllers::Controller> make_my_pd(
//       const pkm::robots::ParallelRobot& model, const pkm::controllers::ParameterReader& p) {
//     return std::make_unique<MyPd>(model, p);
//   }
//   PKM_CONTROLLER_PLUGIN("my_laws", {"my_pd", &make_my_pd})
//
// A scenario's controller names it (`law: "my_pd" plugin: "libmy_laws.so"`; the search:
// plugin_loader.h). The law is a Controller like a built-in one: the same input, the same
// parameters (ParameterReader: a parameter it does not read is refused), the same hand-over and
// internal-force projection (Controller's template method), the same real-time contract.
//
// The host and the plugin share these classes by layout, so a plugin must be built against the
// same pkm-cell: its manifest carries the plugin API version and a fingerprint of the layouts
// (plugin_layout()), and a plugin built otherwise is refused at load, both named.
#include <cstddef>
#include <cstdint>
#include <memory>

#include <Eigen/Core>

#include "pkm/controllers/controller.h"
#include "pkm/controllers/parameters.h"

/// Changes when the entry point or the manifest changes.
#define PKM_CONTROLLER_PLUGIN_API_VERSION 1

namespace pkm::controllers {

using PluginLawFactory = std::unique_ptr<Controller> (*)(const robots::ParallelRobot& model,
                                                         const ParameterReader& parameters);

struct PluginLaw {
  const char* name;  ///< as a scenario's `law` names it
  PluginLawFactory make;
};

struct PluginManifest {
  std::uint32_t api_version;  ///< PKM_CONTROLLER_PLUGIN_API_VERSION it was built with
  std::uint64_t layout;       ///< plugin_layout() it was built with
  const char* name;           ///< the plugin's own name, for messages
  const PluginLaw* laws;
  std::size_t law_count;
};

/// The layouts a plugin shares with its host, in one number: the classes it derives from or is
/// handed (sizes), Eigen's version and the compiler's. Equal for a plugin built against this
/// pkm-cell with this toolchain.
constexpr std::uint64_t plugin_layout() {
  std::uint64_t h = 1469598103934665603ull;
  for (std::uint64_t v :
       {std::uint64_t{sizeof(Controller)}, std::uint64_t{sizeof(ControlInput)},
        std::uint64_t{sizeof(robots::ParallelRobot)}, std::uint64_t{sizeof(robots::Kinematics)},
        std::uint64_t{sizeof(ParameterReader)}, std::uint64_t{sizeof(JointVector)},
        std::uint64_t{EIGEN_WORLD_VERSION}, std::uint64_t{EIGEN_MAJOR_VERSION},
        std::uint64_t{EIGEN_MINOR_VERSION}, std::uint64_t{__GNUC__}})
    h = (h ^ v) * 1099511628211ull;
  return h;
}

/// The entry point's name (the symbol PKM_CONTROLLER_PLUGIN defines).
inline constexpr const char* kPluginEntryPoint = "pkm_controller_plugin";

}  // namespace pkm::controllers

/// Defines the plugin's entry point: its name, then its laws as {"name", &factory} pairs.
#define PKM_CONTROLLER_PLUGIN(PLUGIN_NAME, ...)                                                    \
  extern "C" __attribute__((visibility("default"))) const ::pkm::controllers::PluginManifest*      \
  pkm_controller_plugin() {                                                                        \
    static const ::pkm::controllers::PluginLaw laws[] = {__VA_ARGS__};                             \
    static const ::pkm::controllers::PluginManifest manifest{                                      \
        PKM_CONTROLLER_PLUGIN_API_VERSION, ::pkm::controllers::plugin_layout(), PLUGIN_NAME, laws, \
        sizeof(laws) / sizeof(laws[0])};                                                           \
    return &manifest;                                                                              \
  }
