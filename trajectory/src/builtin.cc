#include "pkm/trajectory/builtin.h"

#include <array>
#include <cstddef>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "pkm/trajectory/pick_and_place.h"
#include "pkm/trajectory/quintic_sequence.h"

namespace pkm::trajectory {
namespace {

// ---------------------------------------------------------------------------------------------
// Thesis Appendix D, as restated in spec §5.1: x, y, z in mm, α in degrees, one column entry per
// way-point X0..Xn, one segment time [s] per segment X(k−1) → Xk. Columns are std::to_array so
// their lengths are deduced from the entries written, and the static_asserts below pin each to
// the X-range the spec gives; a dropped or extra entry fails to compile. Where the spec
// abbreviates a run ("0 for X11..X27") it is written out here with the indices in a comment.
// ---------------------------------------------------------------------------------------------

// D.1 — Dual-V, contribution 1: X0..X8, 8 segments of 0.25 s. Planar robot: z = 0.
constexpr auto kD1X = std::to_array<double>({0, 40, 0, -40, 0, 0, 0, 0, 0});
constexpr auto kD1Y = std::to_array<double>({0, 100, 0, -100, 0, 0, 0, 0, 0});
constexpr auto kD1Z = std::to_array<double>({0, 0, 0, 0, 0, 0, 0, 0, 0});
constexpr auto kD1Alpha = std::to_array<double>({0, 0, 0, 0, 0, 10, 0, -10, 0});
constexpr auto kD1T = std::to_array<double>({0.25, 0.25, 0.25, 0.25, 0.25, 0.25, 0.25, 0.25});

// D.2 — Dual-V, contribution 2: X0..X8, 8 segments of 0.4 s. Planar robot: z = 0.
// α at X7 is −10 where the pattern of the others suggests −15; transcribed as printed.
constexpr auto kD2X = std::to_array<double>({0, 20, 0, -20, 0, 20, 0, -20, 0});
constexpr auto kD2Y = std::to_array<double>({0, 40, 0, -40, 0, -40, 0, 40, 0});
constexpr auto kD2Z = std::to_array<double>({0, 0, 0, 0, 0, 0, 0, 0, 0});
constexpr auto kD2Alpha = std::to_array<double>({0, 15, 0, -15, 0, 15, 0, -10, 0});
constexpr auto kD2T = std::to_array<double>({0.4, 0.4, 0.4, 0.4, 0.4, 0.4, 0.4, 0.4});

// D.3 — VELOCE, contributions 3 and 4: X0..X23, 23 segments of 0.2 s.
// α is printed as "0, then −30 for X1..X12, 0 for X13..X18, then −30 30 −30 30 0": read as
// X0 = 0, X1..X12 = −30 (12 entries), X13..X18 = 0 (6), X19..X23 = −30 30 −30 30 0 (5): 24.
// As printed, X10 = X11 = (−150, −150, 0, −30): segment X10 → X11 does not move (a 0.2 s
// stop); the x/y pattern of X1..X8 suggests y(X10) = +150 was meant. Transcribed as printed.
constexpr auto kD3X = std::to_array<double>({
    0, 150, -150, -150, 150, 150, -150, -150, 150, 150, -150, -150, 150,  // X0..X12
    0, 0,   0,    0,    0,   0,   0,    0,    0,   0,   0,                // X13..X23
});
constexpr auto kD3Y = std::to_array<double>({
    0, 150, 150, -150, -150, 150, 150, -150, -150, 150, -150, -150, -150,  // X0..X12
    0, 0,   0,   0,    0,    0,   0,   0,    0,    0,   0,                 // X13..X23
});
constexpr auto kD3Z = std::to_array<double>({
    0,  0,    0,  0,    0, 0, 0, 0, 0, 0, 0, 0, 0, 0,  // X0..X13
    50, -100, 50, -100,                                // X14..X17
    0,  0,    0,  0,    0, 0,                          // X18..X23
});
constexpr auto kD3Alpha = std::to_array<double>({
    0,                                                           // X0
    -30, -30, -30, -30, -30, -30, -30, -30, -30, -30, -30, -30,  // X1..X12
    0,   0,   0,   0,   0,   0,                                  // X13..X18
    -30, 30,  -30, 30,  0,                                       // X19..X23
});
constexpr auto kD3T = std::to_array<double>({
    0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2,  // X0→X1 .. X11→X12
    0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2,       // X12→X13 .. X22→X23
});

// D.4 — ARROW, contribution 5: X0..X31, 31 segments with the times listed.
constexpr auto kD4X = std::to_array<double>({
    0,   100,  -100, -100, 100, 100, 100, -100, -100, 100, 100,                    // X0..X10
    0,   0,    0,    0,    0,   0,   0,   0,    0,    0,   0,   0, 0, 0, 0, 0, 0,  // X11..X27
    200, -200, 200,  0,                                                            // X28..X31
});
constexpr auto kD4Y = std::to_array<double>({
    0,   100, 100, 100, 100, 100, -100, -100, -100, -100, -100,  // X0..X10
    0,   0,   0,   0,   0,                                       // X11..X15
    100, 100, 100, 100, 100, 100, 100,  100,  100,  100,  100,   // X16..X26
    0,   0,   0,   0,   0,                                       // X27..X31
});
constexpr auto kD4Z = std::to_array<double>({
    0,    -150, -150, 50,   50,   -150, -150, -150, 50, 50, -150,  // X0..X10
    0,    0,    0,    0,    0,    0,                               // X11..X16
    -150, -150, -150, -150, -150,                                  // X17..X21
    50,   50,   50,   50,   50,                                    // X22..X26
    0,                                                             // X27
    -150, -150, -150,                                              // X28..X30
    0,                                                             // X31
});
constexpr auto kD4Alpha = std::to_array<double>({
    0,  0,   0,  0,   0, 0, 0, 0, 0, 0, 0, 0,  // X0..X11
    45, -45, 45, -45,                          // X12..X15
    0,                                         // X16
    45, -45, 45, -45,                          // X17..X20
    0,  0,                                     // X21, X22
    45, -45, 45, -45,                          // X23..X26
    0,  0,   0,  0,   0,                       // X27..X31
});
constexpr auto kD4T = std::to_array<double>({
    0.7, 0.5, 0.5, 0.7, 0.5, 0.7, 0.5, 0.5, 0.5, 0.5,  // X0→X1 .. X9→X10
    0.7, 0.5, 0.7, 0.7, 0.5, 0.7, 0.5, 0.7, 0.5, 0.5,  // X10→X11 .. X19→X20
    0.7, 0.5, 0.5, 0.7, 0.7, 0.7, 0.5, 0.7, 0.7, 0.7,  // X20→X21 .. X29→X30
    0.5,                                               // X30→X31
});

static_assert(kD1X.size() == 9 && kD1Y.size() == 9 && kD1Z.size() == 9 && kD1Alpha.size() == 9 &&
              kD1T.size() == 8);
static_assert(kD2X.size() == 9 && kD2Y.size() == 9 && kD2Z.size() == 9 && kD2Alpha.size() == 9 &&
              kD2T.size() == 8);
static_assert(kD3X.size() == 24 && kD3Y.size() == 24 && kD3Z.size() == 24 &&
              kD3Alpha.size() == 24 && kD3T.size() == 23);
static_assert(kD4X.size() == 32 && kD4Y.size() == 32 && kD4Z.size() == 32 &&
              kD4Alpha.size() == 32 && kD4T.size() == 31);

struct AppendixDTable {
  std::span<const double> x_mm, y_mm, z_mm, alpha_deg;
  std::span<const double> segment_times_s;  // one fewer than the way-points
};

// mm → m by division (not × 1e-3) so 150 mm is exactly the double nearest 0.150.
constexpr double kMillimetresPerMetre = 1000.0;
constexpr double kRadiansPerDegree = std::numbers::pi / 180.0;

QuinticSequence make_appendix_d(const AppendixDTable& table, std::string name) {
  std::vector<Waypoint> waypoints(table.x_mm.size());
  for (std::size_t k = 0; k < waypoints.size(); ++k) {
    waypoints[k].offset =
        Xyza(table.x_mm[k] / kMillimetresPerMetre, table.y_mm[k] / kMillimetresPerMetre,
             table.z_mm[k] / kMillimetresPerMetre, table.alpha_deg[k] * kRadiansPerDegree);
    waypoints[k].segment_time_s = k == 0 ? 0.0 : table.segment_times_s[k - 1];
  }
  return QuinticSequence(std::move(waypoints), std::move(name));
}

constexpr std::array<std::string_view, 5> kBuiltinNames = {"D.1", "D.2", "D.3", "D.4",
                                                           "delta_pick_and_place"};

}  // namespace

std::vector<std::string_view> builtin_names() {
  return {kBuiltinNames.begin(), kBuiltinNames.end()};
}

std::unique_ptr<Trajectory> make_builtin(std::string_view name) {
  const auto make = [name](const AppendixDTable& table) {
    return std::make_unique<QuinticSequence>(make_appendix_d(table, std::string(name)));
  };
  if (name == "D.1") return make({kD1X, kD1Y, kD1Z, kD1Alpha, kD1T});
  if (name == "D.2") return make({kD2X, kD2Y, kD2Z, kD2Alpha, kD2T});
  if (name == "D.3") return make({kD3X, kD3Y, kD3Z, kD3Alpha, kD3T});
  if (name == "D.4") return make({kD4X, kD4Y, kD4Z, kD4Alpha, kD4T});
  if (name == "delta_pick_and_place") return std::make_unique<PickAndPlace>();

  std::string message = "unknown trajectory \"" + std::string(name) + "\"; valid names:";
  for (std::size_t k = 0; k < kBuiltinNames.size(); ++k) {
    message += (k == 0 ? " " : ", ");
    message += kBuiltinNames[k];
  }
  throw std::invalid_argument(message);
}

}  // namespace pkm::trajectory
