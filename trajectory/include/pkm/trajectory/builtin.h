#pragma once
// The named reference trajectories of the thesis (spec §5.1 Appendix D tables, §5.2).
#include <memory>
#include <string_view>
#include <vector>

#include "pkm/trajectory/trajectory.h"

namespace pkm::trajectory {

/// The names make_builtin() accepts, in a stable order:
/// "D.1" (Dual-V, contribution 1), "D.2" (Dual-V, contribution 2), "D.3" (VELOCE,
/// contributions 3 and 4), "D.4" (ARROW, contribution 5), "delta_pick_and_place" (Delta).
std::vector<std::string_view> builtin_names();

/// A new instance of the named trajectory: "D.x" are QuinticSequence objects with the spec
/// tables converted to SI (mm → m, degrees → rad; z = 0 for the planar D.1/D.2), and
/// "delta_pick_and_place" is a PickAndPlace with default parameters. Each is ONE pass (D.1 2.0 s,
/// D.2 3.2 s, D.3 4.6 s, D.4 18.5 s, pick-and-place 1.2 s); wrap it in Repeated for a longer run.
/// Every one starts and ends at the same point at rest: offset zero for "D.x", pick 1
/// (−50, −50, 0) mm for the pick-and-place.
/// Throws std::invalid_argument, listing the valid names, if `name` is not one of them.
/// Not real-time safe.
std::unique_ptr<Trajectory> make_builtin(std::string_view name);

}  // namespace pkm::trajectory
