#pragma once
// The supervisor's duration settings, each written once with its default and the range it must
// lie in: the graph loader refuses a value outside it (file:line:column), the supervisor's
// configuration starts from the default, and the core checks the same range (a configuration
// built in code). Header only: the loader reads it without the supervisor.
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <string_view>

namespace pkm::supervisor {

/// A duration (s) in (0, max_s]; max_s = +inf: any finite duration > 0.
struct DurationSetting {
  std::string_view name;
  double default_s;
  double max_s;
  bool accepts(double s) const noexcept { return s > 0 && std::isfinite(s) && s <= max_s; }
  /// "expected a duration in (0, 60] s", or "expected a duration > 0 s".
  std::string expected() const {
    if (!std::isfinite(max_s)) return "expected a duration > 0 s";
    char text[64];
    std::snprintf(text, sizeof text, "expected a duration in (0, %g] s", max_s);
    return text;
  }
};

inline constexpr double kAnyDuration = std::numeric_limits<double>::infinity();
/// Saturated this long without a break: a trip (check sustained_saturation).
inline constexpr DurationSetting kSaturationTripAfter{"sustained_saturation_s", 0.2, kAnyDuration};
/// No state this long (wall time): the plant is lost.
inline constexpr DurationSetting kPlantTimeout{"plant_timeout_s", 2.0, kAnyDuration};
/// A reset's cycle to the first re-timed cycle (supervisor.resume).
inline constexpr DurationSetting kResumeLead{"lead_s", 0.2, 5.0};
/// The re-entry quintic's duration (supervisor.resume).
inline constexpr DurationSetting kReentry{"reentry_s", 1.0, 60.0};
/// Lockstep: how long a command waits for a standby's answer before it is out of step.
inline constexpr DurationSetting kStandbyWait{"standby_wait_s", 1.0, 60.0};
/// A category-2 hold drifting further than this (m): torque off.
inline constexpr double kHoldDriftMaxM = 0.002;
/// The most cycles a controlled stop's standstill window spans (it keeps their poses inline).
inline constexpr int kMaxStandstillCycles = 1000;

}  // namespace pkm::supervisor
