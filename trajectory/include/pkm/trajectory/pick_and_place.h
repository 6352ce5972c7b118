#pragma once
// The Delta's semi-elliptic pick-and-place cycle (spec §5.2, after Codourey).
#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "pkm/trajectory/trajectory.h"
#include "pkm/types.h"

namespace pkm::trajectory {

/// Parameters of PickAndPlace. Defaults reproduce the thesis figure: the stops span
/// x, y ∈ [−50, 50] mm and the arcs rise 20 mm above the pick/place level (about −420 mm to
/// −400 mm in the Delta's frame, so the Delta's home pose belongs at the pick/place level).
struct PickAndPlaceParams {
  /// (x, y) offsets [m] of pick 1, place 1, pick 2, place 2, visited in this order and then
  /// back to pick 1. All stops are at z = 0 (the pick/place level), α = 0.
  std::array<Eigen::Vector2d, 4> stops_xy_m = {
      Eigen::Vector2d(-0.05, -0.05), Eigen::Vector2d(0.05, -0.05), Eigen::Vector2d(0.05, 0.05),
      Eigen::Vector2d(-0.05, 0.05)};
  double apex_height_m = 0.020;  ///< h: arc height above the pick/place level [m], ≥ 0.
  double move_time_s = 0.25;     ///< Duration of each of the 4 moves [s], > 0.
  double dwell_time_s = 0.05;    ///< Rest at each stop before leaving it [s], ≥ 0.
};

/// One cycle: for k = 0..3, rest at stop k for dwell_time_s, then move to stop k+1 (mod 4) in
/// move_time_s along a semi-ellipse in the vertical plane through the chord:
///   θ = π s(τ)  (s the quintic law [5.1], τ = time into the move / move_time_s)
///   p_xy(θ) = m − (D/2) cos θ · û,   z(θ) = h sin θ
/// with m the chord midpoint, D its length and û its unit direction. θ goes 0 → π, so each
/// move starts and ends at rest (θ̇ = θ̈ = 0 there), the apex z = h is reached at mid-move
/// (τ = ½) above the chord midpoint, and x, y stay on the chord between its end points.
/// duration_s() = 4 (dwell_time_s + move_time_s); the cycle ends at pick 1 at rest, so it
/// repeats seamlessly (see Repeated).
///
/// As with QuinticSequence, the jerk is discontinuous at the start and end of every move.
class PickAndPlace final : public Trajectory {
 public:
  using Params = PickAndPlaceParams;
  static constexpr std::size_t kStopCount = 4;

  /// Throws std::invalid_argument naming the offending field if: a stop coordinate is not
  /// finite; two consecutive stops (including place 2 → pick 1) coincide (a move needs a chord);
  /// apex_height_m is negative or not finite; move_time_s is not > 0 and finite; dwell_time_s
  /// is negative or not finite. Not real-time safe (allocates the name).
  explicit PickAndPlace(const PickAndPlaceParams& params = PickAndPlaceParams{},
                        std::string name = "delta_pick_and_place");

  double duration_s() const override { return kStopCount * stop_period_s_; }

  /// O(1), no allocation.
  CartesianSample sample(double time_s) const noexcept override;

  std::string_view name() const override { return name_; }

  const PickAndPlaceParams& params() const { return params_; }

  /// The 4 stops (pick 1, place 1, pick 2, place 2) as Xyza offsets (z = 0, α = 0), for
  /// feasibility checks by index. Allocates.
  std::vector<Xyza> stop_points() const;
  /// Stops and apexes in visiting order: stop 0, apex 0, stop 1, …
  std::vector<Xyza> key_points() const override;

  /// The apex of move k (stop k → stop k+1 mod 4): chord midpoint at z = h. With stop_points()
  /// these bound the whole motion (it stays in the box they span). Allocates.
  std::vector<Xyza> apex_points() const;

 private:
  struct Move {
    Eigen::Vector2d midpoint_xy_m;  // m
    Eigen::Vector2d unit_chord;     // û, from this stop to the next
    double half_chord_m;            // D/2
  };

  PickAndPlaceParams params_;
  std::string name_;
  double stop_period_s_;  // dwell + move
  std::array<Move, kStopCount> moves_;
};

}  // namespace pkm::trajectory
