#include "pkm/controllers/registry.h"

#include <array>
#include <string>

#include "laws.h"
#include "pkm/controllers/l1.h"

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

}  // namespace pkm::controllers
