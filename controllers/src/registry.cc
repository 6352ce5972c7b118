#include "pkm/controllers/registry.h"

#include <array>
#include <string>

#include "laws.h"
#include "pkm/controllers/l1.h"
#include "pkm/controllers/plugin_loader.h"

namespace pkm::controllers {
namespace {

struct Entry {
  std::string_view name;
  LawFactory factory;
};

// Spec §4 order.
constexpr std::array kLaws = {
    Entry{"pd", &make_pd},
    Entry{"pd_gravity", &make_pd_gravity},
    Entry{"pd_feedforward", &make_pd_feedforward},
    Entry{"augmented_pd", &make_augmented_pd},
    Entry{"computed_torque", &make_computed_torque},
    Entry{"dcal", &make_dcal},
    Entry{"nonlinear_gain_dcal", &make_nonlinear_gain_dcal},
    Entry{"rise", &make_rise},
    Entry{"rise_nominal_ff", &make_rise_nominal_ff},
    Entry{"adaptive_rise", &make_adaptive_rise},
    Entry{"l1", &make_l1},
    Entry{"l1_nominal_ff", &make_l1_nominal_ff},
    Entry{"l1_adaptive_ff", &make_l1_adaptive_ff},
};

}  // namespace

std::vector<std::string_view> law_names() {
  std::vector<std::string_view> names;
  for (const auto& e : kLaws) names.push_back(e.name);
  return names;
}

std::unique_ptr<Controller> make_controller(std::string_view law,
                                            const robots::ParallelRobot& model,
                                            const ParameterSet& parameters) {
  for (const auto& e : kLaws) {
    if (e.name != law) continue;
    const ParameterReader reader(std::string(law), parameters);
    auto controller = e.factory(model, reader);
    reader.finish();  // any parameter the law did not read is a typo
    return controller;
  }
  std::string valid;
  for (const auto& e : kLaws) valid += (valid.empty() ? "" : ", ") + std::string(e.name);
  throw ParameterError("unknown control law '" + std::string(law) + "'; valid laws: " + valid);
}

std::unique_ptr<Controller> make_controller(std::string_view law,
                                            const robots::ParallelRobot& model,
                                            const ParameterSet& parameters,
                                            const std::filesystem::path& plugin) {
  if (plugin.empty()) return make_controller(law, model, parameters);
  const LoadedPlugin& p = load_plugin(plugin);
  const PluginLawFactory make = p.factory(law);
  const ParameterReader reader(std::string(law), parameters);
  std::unique_ptr<Controller> controller;
  try {
    controller = make(model, reader);
  } catch (const ParameterError&) {
    throw;  // the law's own parameter refusal, as a built-in law's
  } catch (const std::exception& e) {
    throw PluginError(p.path + ": law " + std::string(law) +
                      ": its constructor threw: " + e.what());
  } catch (...) {
    throw PluginError(p.path + ": law " + std::string(law) + ": its constructor threw");
  }
  if (!controller || controller->num_actuators() != model.num_actuators())
    throw PluginError(p.path + ": law " + std::string(law) + ": made no law for the " +
                      std::to_string(model.num_actuators()) + " actuators of " + model.name());
  reader.finish();
  return controller;
}

}  // namespace pkm::controllers
