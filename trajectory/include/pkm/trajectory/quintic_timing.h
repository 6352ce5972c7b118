#pragma once
// The quintic timing law of the thesis's point-to-point motions [5.1–5.4], shared by
// QuinticSequence and PickAndPlace.

namespace pkm::trajectory {

/// s(τ) and its derivatives with respect to normalised time τ = (t − t0)/T ∈ [0, 1].
/// Divide by T, T², T³ for derivatives with respect to t.
struct QuinticTiming {
  double s = 0.0;        ///< s ∈ [0, 1]
  double ds_dtau = 0.0;  ///< s'  = 30τ²(1 − τ)²       ; 0 at both ends, peak 1.875 at τ = ½
  double d2s_dtau2 = 0.0;  ///< s'' = 60τ(1 − τ)(1 − 2τ) ; 0 at both ends, peak ±10/√3
  /// s''' = 60(1 − 6τ + 6τ²): equals 60 at BOTH ends, so between two motions (or a motion and a
  /// rest) the jerk jumps. This is the discontinuity spec §5.1 warns about for RISE, which
  /// assumes references smooth up to the 3rd/4th derivative.
  double d3s_dtau3 = 0.0;
};

/// Peak of s'(τ), reached at τ = ½: a motion of length D in time T peaks at 1.875·D/T.
inline constexpr double kQuinticPeakRate = 1.875;

/// s = 10τ³ − 15τ⁴ + 6τ⁵ [5.1] and its derivatives. τ outside [0, 1] (or NaN → 0) is clamped to
/// the nearest end: s, s', s'' are then those of the rest state there, while s''' is the
/// one-sided limit from inside the motion (60), not the 0 of a robot at rest.
constexpr QuinticTiming quintic_timing(double tau) noexcept {
  const double t = !(tau > 0.0) ? 0.0 : (tau > 1.0 ? 1.0 : tau);
  const double one_minus_t = 1.0 - t;
  QuinticTiming q;
  // Factored forms: exact 0 and 1 at the ends, so consecutive motions meet bit for bit.
  q.s = t * t * t * (10.0 + t * (-15.0 + 6.0 * t));
  q.ds_dtau = 30.0 * t * t * one_minus_t * one_minus_t;
  q.d2s_dtau2 = 60.0 * t * one_minus_t * (1.0 - 2.0 * t);
  q.d3s_dtau3 = 60.0 * (1.0 - 6.0 * t + 6.0 * t * t);
  return q;
}

}  // namespace pkm::trajectory
