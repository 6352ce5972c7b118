#include "pkm/trajectory/hold.h"

#include <limits>

namespace pkm::trajectory {

Hold::Hold() : duration_s_(std::numeric_limits<double>::infinity()) {}

Hold::Hold(double duration_s) : duration_s_(duration_s) {}

CartesianSample Hold::sample(double time_s) const noexcept {
  CartesianSample s;
  s.time_s = time_s;
  return s;
}

}  // namespace pkm::trajectory
