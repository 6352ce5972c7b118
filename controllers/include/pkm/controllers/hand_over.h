#pragma once
// Bumpless transfer, written once: Controller::hand_over() (a law taking over in process) and the
// supervisor's hot swap of a remote controller both use it. Real-time: nothing here allocates.
#include "pkm/types.h"

namespace pkm::controllers {

/// After start(applied), the first effort passed through apply() comes out as `applied` exactly;
/// the difference between the new source's own effort and what it outputs then decays as
/// exp(−t/τ).
class HandOver {
 public:
  /// `n` actuators; τ = `time_constant_s` ≥ 0 (0: no hand-over, apply() changes nothing).
  HandOver(int n, double time_constant_s);

  /// RT. A hand-over from the effort being applied now (ignored if ill-sized or not finite).
  void start(const JointVector& applied) noexcept;
  /// RT. The new source's own `effort`, `dt` after the previous call: adds the decaying offset.
  void apply(double dt, JointVector& effort) noexcept;
  /// RT. No hand-over under way.
  void reset() noexcept;

  double time_constant_s() const { return tau_; }

 private:
  int n_;
  double tau_;
  bool pending_ = false;
  JointVector applied_, offset_;
};

}  // namespace pkm::controllers
