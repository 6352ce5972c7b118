#pragma once
// The reference of a cell that stays up with no motion asked for: the home pose (offset zero),
// at rest, for ever. The one trajectory without an end: duration_s() is +∞ (a finite one only
// where a check samples it), and a run of it is open-ended (it ends when the cell is stopped),
// so nothing counts its samples from it.
#include "pkm/trajectory/trajectory.h"

namespace pkm::trajectory {

class Hold final : public Trajectory {
 public:
  Hold();                            ///< for ever
  explicit Hold(double duration_s);  ///< a finite hold, for a check that samples it
  double duration_s() const override { return duration_s_; }
  CartesianSample sample(double time_s) const noexcept override;
  std::string_view name() const override { return "hold"; }
  std::vector<Xyza> key_points() const override { return {Xyza::Zero()}; }

 private:
  double duration_s_;
};

}  // namespace pkm::trajectory
