// Tests of pkm_trajectory: one test per promise the headers make.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <new>
#include <numbers>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pkm/testing/allocation_counter.h"
#include "pkm/trajectory/builtin.h"
#include "pkm/trajectory/pick_and_place.h"
#include "pkm/trajectory/quintic_sequence.h"
#include "pkm/trajectory/quintic_timing.h"
#include "pkm/trajectory/repeated.h"
#include "pkm/trajectory/trajectory.h"

namespace pkm::trajectory {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// A spec-table point: mm and degrees in, SI out.
Xyza mm_deg(double x_mm, double y_mm, double z_mm, double alpha_deg) {
  return Xyza(x_mm / 1000.0, y_mm / 1000.0, z_mm / 1000.0, alpha_deg * kDeg);
}

double max_abs(const Xyza& value) {
  return value.cwiseAbs().maxCoeff();
}

::testing::AssertionResult near(const Xyza& actual, const Xyza& expected, double tolerance) {
  const double error = max_abs(actual - expected);
  if (error <= tolerance) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "got (" << actual.transpose() << "), expected (" << expected.transpose()
         << "), max error " << error << " > " << tolerance;
}

::testing::AssertionResult at_rest(const CartesianSample& sample) {
  if (sample.velocity.isZero(0.0) && sample.acceleration.isZero(0.0)) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure()
         << "at t = " << sample.time_s << ": velocity (" << sample.velocity.transpose()
         << "), acceleration (" << sample.acceleration.transpose() << ")";
}

const QuinticSequence& as_quintic(const Trajectory& trajectory) {
  const auto* sequence = dynamic_cast<const QuinticSequence*>(&trajectory);
  if (sequence == nullptr) throw std::logic_error("not a QuinticSequence");
  return *sequence;
}

/// Ẋ against a central difference of X and Ẍ against one of Ẋ, at random times, each error
/// relative to the trajectory's peak |Ẋ| or |Ẍ| (per axis, over a dense grid). Stencils that
/// would straddle a point of `breaks_s` (where the jerk jumps and the Ẍ difference is only
/// O(h) accurate) are skipped.
void expect_derivatives_match_finite_differences(const Trajectory& trajectory,
                                                 const std::vector<double>& breaks_s) {
  constexpr double kStep = 1e-5;
  constexpr double kRelativeTolerance = 1e-6;
  constexpr int kTimes = 2000;
  const double duration = trajectory.duration_s();

  double peak_velocity = 0.0;
  double peak_acceleration = 0.0;
  for (int i = 0; i <= 20000; ++i) {
    const CartesianSample s = trajectory.sample(duration * i / 20000.0);
    peak_velocity = std::max(peak_velocity, max_abs(s.velocity));
    peak_acceleration = std::max(peak_acceleration, max_abs(s.acceleration));
  }
  ASSERT_GT(peak_velocity, 0.0);
  ASSERT_GT(peak_acceleration, 0.0);

  std::mt19937 random(12345);
  std::uniform_real_distribution<double> uniform(0.0, duration);
  int checked = 0;
  for (int i = 0; i < kTimes; ++i) {
    const double t = uniform(random);
    const bool near_break = std::any_of(breaks_s.begin(), breaks_s.end(),
                                        [t](double b) { return std::abs(t - b) < 3 * kStep; });
    if (near_break || t < 3 * kStep || t > duration - 3 * kStep) continue;
    const CartesianSample before = trajectory.sample(t - kStep);
    const CartesianSample now = trajectory.sample(t);
    const CartesianSample after = trajectory.sample(t + kStep);
    const Xyza velocity_fd = (after.position - before.position) / (2 * kStep);
    const Xyza acceleration_fd = (after.velocity - before.velocity) / (2 * kStep);
    EXPECT_LE(max_abs(velocity_fd - now.velocity), kRelativeTolerance * peak_velocity)
        << trajectory.name() << " at t = " << t;
    EXPECT_LE(max_abs(acceleration_fd - now.acceleration), kRelativeTolerance * peak_acceleration)
        << trajectory.name() << " at t = " << t;
    ++checked;
  }
  EXPECT_GT(checked, kTimes / 2) << "too many times skipped";
}

std::vector<double> arrival_times(const QuinticSequence& sequence) {
  std::vector<double> times;
  for (std::size_t k = 0; k < sequence.waypoints().size(); ++k) {
    times.push_back(sequence.arrival_time_s(k));
  }
  return times;
}

// An uneven sequence exercising all four axes and different segment times.
QuinticSequence make_test_sequence() {
  return QuinticSequence({{Xyza(0.0, 0.0, 0.0, 0.0), 0.0},
                          {Xyza(0.10, -0.05, 0.02, 0.3), 0.5},
                          {Xyza(-0.04, 0.08, -0.01, -0.2), 0.3},
                          {Xyza(0.0, 0.0, 0.0, 0.0), 0.9},
                          {Xyza(0.0, 0.0, 0.0, 0.0), 0.2},  // a stop in place
                          {Xyza(0.2, 0.2, 0.2, 1.0), 0.45}},
                         "test");
}

// ---------------------------------------------------------------------------------------------
// Quintic timing law [5.1]
// ---------------------------------------------------------------------------------------------

TEST(QuinticTimingTest, EndsAtRestAndPeaksAtMidpoint) {
  const QuinticTiming start = quintic_timing(0.0);
  const QuinticTiming end = quintic_timing(1.0);
  const QuinticTiming middle = quintic_timing(0.5);
  EXPECT_EQ(start.s, 0.0);
  EXPECT_EQ(start.ds_dtau, 0.0);
  EXPECT_EQ(start.d2s_dtau2, 0.0);
  EXPECT_EQ(end.s, 1.0);
  EXPECT_EQ(end.ds_dtau, 0.0);
  EXPECT_EQ(end.d2s_dtau2, 0.0);
  EXPECT_EQ(middle.s, 0.5);
  EXPECT_DOUBLE_EQ(middle.ds_dtau, kQuinticPeakRate);
  EXPECT_NEAR(quintic_timing(0.5 - std::sqrt(3.0) / 6.0).d2s_dtau2, 10.0 / std::sqrt(3.0), 1e-12);
}

TEST(QuinticTimingTest, JerkIsNonzeroAtBothEndsSoItJumpsAtWaypoints) {
  // Documents spec §5.1's caveat: s''' = 60 at τ = 0 and τ = 1, while a robot at rest has 0.
  EXPECT_DOUBLE_EQ(quintic_timing(0.0).d3s_dtau3, 60.0);
  EXPECT_DOUBLE_EQ(quintic_timing(1.0).d3s_dtau3, 60.0);
}

TEST(QuinticTimingTest, ClampsOutOfRangeAndNan) {
  EXPECT_EQ(quintic_timing(-0.5).s, 0.0);
  EXPECT_EQ(quintic_timing(1.5).s, 1.0);
  EXPECT_EQ(quintic_timing(std::nan("")).s, 0.0);
}

TEST(QuinticTimingTest, MatchesThePolynomial) {
  for (double tau = 0.0; tau <= 1.0; tau += 0.01) {
    const double expected = 10 * std::pow(tau, 3) - 15 * std::pow(tau, 4) + 6 * std::pow(tau, 5);
    EXPECT_NEAR(quintic_timing(tau).s, expected, 1e-14) << "tau = " << tau;
  }
}

// ---------------------------------------------------------------------------------------------
// QuinticSequence
// ---------------------------------------------------------------------------------------------

TEST(QuinticSequenceTest, PassesThroughEveryWaypointAtItsTimeAtRest) {
  const QuinticSequence sequence = make_test_sequence();
  double arrival_s = 0.0;
  for (std::size_t k = 0; k < sequence.waypoints().size(); ++k) {
    if (k > 0) arrival_s += sequence.waypoints()[k].segment_time_s;
    EXPECT_NEAR(sequence.arrival_time_s(k), arrival_s, 1e-15);
    const CartesianSample s = sequence.sample(arrival_s);
    EXPECT_TRUE(near(s.position, sequence.waypoints()[k].offset, 1e-15)) << "waypoint " << k;
    EXPECT_TRUE(at_rest(s)) << "waypoint " << k;
  }
  EXPECT_NEAR(sequence.duration_s(), 0.5 + 0.3 + 0.9 + 0.2 + 0.45, 1e-15);
}

TEST(QuinticSequenceTest, MatchesTheFormulaAtRandomTimes) {
  // A linear search written independently of the library's binary search.
  const QuinticSequence sequence = make_test_sequence();
  const std::vector<Waypoint>& waypoints = sequence.waypoints();
  std::mt19937 random(7);
  std::uniform_real_distribution<double> uniform(0.0, sequence.duration_s());
  for (int i = 0; i < 500; ++i) {
    const double t = uniform(random);
    double start_s = 0.0;
    std::size_t k = 1;
    while (k + 1 < waypoints.size() && t >= start_s + waypoints[k].segment_time_s) {
      start_s += waypoints[k].segment_time_s;
      ++k;
    }
    const double period = waypoints[k].segment_time_s;
    const double tau = (t - start_s) / period;
    const Xyza displacement = waypoints[k].offset - waypoints[k - 1].offset;
    const double s = 10 * std::pow(tau, 3) - 15 * std::pow(tau, 4) + 6 * std::pow(tau, 5);
    const double ds = (30 * tau * tau - 60 * std::pow(tau, 3) + 30 * std::pow(tau, 4)) / period;
    const double dds = (60 * tau - 180 * tau * tau + 120 * std::pow(tau, 3)) / (period * period);
    const CartesianSample sample = sequence.sample(t);
    EXPECT_TRUE(near(sample.position, waypoints[k - 1].offset + s * displacement, 1e-12));
    EXPECT_TRUE(near(sample.velocity, ds * displacement, 1e-11));
    EXPECT_TRUE(near(sample.acceleration, dds * displacement, 1e-10));
  }
}

TEST(QuinticSequenceTest, DerivativesMatchFiniteDifferences) {
  const QuinticSequence sequence = make_test_sequence();
  expect_derivatives_match_finite_differences(sequence, arrival_times(sequence));
}

TEST(QuinticSequenceTest, PeakVelocityOfOneSegmentIs1875DOverT) {
  const Xyza displacement(0.12, -0.3, 0.05, 0.7);
  const double period = 0.4;
  const QuinticSequence sequence({{Xyza::Zero(), 0.0}, {displacement, period}});
  const Xyza expected_peak = kQuinticPeakRate * displacement / period;
  EXPECT_TRUE(near(sequence.sample(period / 2).velocity, expected_peak, 1e-14));
  for (int i = 0; i <= 1000; ++i) {
    const Xyza velocity = sequence.sample(period * i / 1000.0).velocity;
    EXPECT_LE(velocity.norm(), expected_peak.norm() * (1 + 1e-15));
  }
}

TEST(QuinticSequenceTest, ClampsTimeAndEchoesIt) {
  const QuinticSequence sequence = make_test_sequence();
  const Xyza first = sequence.waypoints().front().offset;
  const Xyza last = sequence.waypoints().back().offset;
  for (double t : {-1.0, -1e-9, std::nan("")}) {
    const CartesianSample s = sequence.sample(t);
    EXPECT_TRUE(near(s.position, first, 0.0)) << t;
    EXPECT_TRUE(at_rest(s)) << t;
  }
  for (double t : {sequence.duration_s(), sequence.duration_s() + 1e-9, 1e300}) {
    const CartesianSample s = sequence.sample(t);
    EXPECT_TRUE(near(s.position, last, 0.0)) << t;
    EXPECT_TRUE(at_rest(s)) << t;
  }
  EXPECT_EQ(sequence.sample(-2.5).time_s, -2.5);
  EXPECT_EQ(sequence.sample(99.0).time_s, 99.0);
  EXPECT_EQ(sequence.name(), "test");
}

// ---------------------------------------------------------------------------------------------
// Built-in sequences (spec §5.1 tables, §5.2)
// ---------------------------------------------------------------------------------------------

TEST(BuiltinTest, NamesAreTheFiveDocumented) {
  const std::vector<std::string_view> expected = {"D.1", "D.2", "D.3", "D.4",
                                                  "delta_pick_and_place"};
  EXPECT_EQ(builtin_names(), expected);
  for (std::string_view name : builtin_names()) EXPECT_EQ(make_builtin(name)->name(), name);
}

TEST(BuiltinTest, D1TableSizesAndValues) {
  const auto trajectory = make_builtin("D.1");
  const QuinticSequence& d1 = as_quintic(*trajectory);
  ASSERT_EQ(d1.waypoints().size(), 9u);
  EXPECT_NEAR(d1.duration_s(), 2.0, 1e-12);
  for (std::size_t k = 1; k < 9; ++k) EXPECT_EQ(d1.waypoints()[k].segment_time_s, 0.25);
  EXPECT_TRUE(near(d1.waypoints()[1].offset, mm_deg(40, 100, 0, 0), 1e-15));
  EXPECT_TRUE(near(d1.waypoints()[3].offset, mm_deg(-40, -100, 0, 0), 1e-15));
  EXPECT_TRUE(near(d1.waypoints()[5].offset, mm_deg(0, 0, 0, 10), 1e-15));
  EXPECT_TRUE(near(d1.waypoints()[7].offset, mm_deg(0, 0, 0, -10), 1e-15));
}

TEST(BuiltinTest, D2TableSizesAndValues) {
  const auto trajectory = make_builtin("D.2");
  const QuinticSequence& d2 = as_quintic(*trajectory);
  ASSERT_EQ(d2.waypoints().size(), 9u);
  EXPECT_NEAR(d2.duration_s(), 3.2, 1e-12);
  for (std::size_t k = 1; k < 9; ++k) EXPECT_EQ(d2.waypoints()[k].segment_time_s, 0.4);
  EXPECT_TRUE(near(d2.waypoints()[1].offset, mm_deg(20, 40, 0, 15), 1e-15));
  EXPECT_TRUE(near(d2.waypoints()[5].offset, mm_deg(20, -40, 0, 15), 1e-15));
  EXPECT_TRUE(near(d2.waypoints()[7].offset, mm_deg(-20, 40, 0, -10), 1e-15));
}

TEST(BuiltinTest, D3TableSizesAndValues) {
  const auto trajectory = make_builtin("D.3");
  const QuinticSequence& d3 = as_quintic(*trajectory);
  ASSERT_EQ(d3.waypoints().size(), 24u);
  EXPECT_NEAR(d3.duration_s(), 4.6, 1e-12);
  for (std::size_t k = 1; k < 24; ++k) EXPECT_EQ(d3.waypoints()[k].segment_time_s, 0.2);
  EXPECT_EQ(d3.waypoints()[1].offset, Xyza(0.150, 0.150, 0.0, -30 * kDeg));
  EXPECT_TRUE(near(d3.waypoints()[2].offset, mm_deg(-150, 150, 0, -30), 1e-15));
  EXPECT_TRUE(near(d3.waypoints()[12].offset, mm_deg(150, -150, 0, -30), 1e-15));
  EXPECT_TRUE(near(d3.waypoints()[13].offset, mm_deg(0, 0, 0, 0), 0.0));
  EXPECT_TRUE(near(d3.waypoints()[14].offset, mm_deg(0, 0, 50, 0), 1e-15));
  EXPECT_TRUE(near(d3.waypoints()[15].offset, mm_deg(0, 0, -100, 0), 1e-15));
  EXPECT_TRUE(near(d3.waypoints()[17].offset, mm_deg(0, 0, -100, 0), 1e-15));
  EXPECT_TRUE(near(d3.waypoints()[19].offset, mm_deg(0, 0, 0, -30), 1e-15));
  EXPECT_TRUE(near(d3.waypoints()[22].offset, mm_deg(0, 0, 0, 30), 1e-15));
  EXPECT_TRUE(near(d3.waypoints()[23].offset, Xyza::Zero(), 0.0));
}

TEST(BuiltinTest, D4TableSizesAndValues) {
  // The 31 segment times, transcribed again here from spec §5.1 independently of builtin.cc.
  const std::vector<double> times = {0.7, 0.5, 0.5, 0.7, 0.5, 0.7, 0.5, 0.5, 0.5, 0.5, 0.7,
                                     0.5, 0.7, 0.7, 0.5, 0.7, 0.5, 0.7, 0.5, 0.5, 0.7, 0.5,
                                     0.5, 0.7, 0.7, 0.7, 0.5, 0.7, 0.7, 0.7, 0.5};
  ASSERT_EQ(times.size(), 31u);
  const auto trajectory = make_builtin("D.4");
  const QuinticSequence& d4 = as_quintic(*trajectory);
  ASSERT_EQ(d4.waypoints().size(), 32u);
  for (std::size_t k = 1; k < 32; ++k) {
    EXPECT_EQ(d4.waypoints()[k].segment_time_s, times[k - 1]) << "segment into X" << k;
  }
  EXPECT_NEAR(d4.duration_s(), std::accumulate(times.begin(), times.end(), 0.0), 1e-12);
  EXPECT_NEAR(d4.duration_s(), 18.5, 1e-12);
  EXPECT_TRUE(near(d4.waypoints()[1].offset, mm_deg(100, 100, -150, 0), 1e-15));
  EXPECT_TRUE(near(d4.waypoints()[6].offset, mm_deg(100, -100, -150, 0), 1e-15));
  EXPECT_TRUE(near(d4.waypoints()[10].offset, mm_deg(100, -100, -150, 0), 1e-15));
  EXPECT_TRUE(near(d4.waypoints()[11].offset, Xyza::Zero(), 0.0));
  EXPECT_TRUE(near(d4.waypoints()[12].offset, mm_deg(0, 0, 0, 45), 1e-15));
  EXPECT_TRUE(near(d4.waypoints()[15].offset, mm_deg(0, 0, 0, -45), 1e-15));
  EXPECT_TRUE(near(d4.waypoints()[16].offset, mm_deg(0, 100, 0, 0), 1e-15));
  EXPECT_TRUE(near(d4.waypoints()[17].offset, mm_deg(0, 100, -150, 45), 1e-15));
  EXPECT_TRUE(near(d4.waypoints()[21].offset, mm_deg(0, 100, -150, 0), 1e-15));
  EXPECT_TRUE(near(d4.waypoints()[22].offset, mm_deg(0, 100, 50, 0), 1e-15));
  EXPECT_TRUE(near(d4.waypoints()[26].offset, mm_deg(0, 100, 50, -45), 1e-15));
  EXPECT_TRUE(near(d4.waypoints()[27].offset, Xyza::Zero(), 0.0));
  EXPECT_TRUE(near(d4.waypoints()[28].offset, mm_deg(200, 0, -150, 0), 1e-15));
  EXPECT_TRUE(near(d4.waypoints()[29].offset, mm_deg(-200, 0, -150, 0), 1e-15));
  EXPECT_TRUE(near(d4.waypoints()[31].offset, Xyza::Zero(), 0.0));
}

TEST(BuiltinTest, EveryBuiltinIsClosedAtRestAndRepeatable) {
  for (std::string_view name : builtin_names()) {
    const auto trajectory = make_builtin(name);
    const CartesianSample first = trajectory->sample(0.0);
    const CartesianSample last = trajectory->sample(trajectory->duration_s());
    EXPECT_TRUE(near(first.position, last.position, 0.0)) << name;
    EXPECT_TRUE(at_rest(first)) << name;
    EXPECT_TRUE(at_rest(last)) << name;
    EXPECT_NO_THROW(Repeated(make_builtin(name), 20.0)) << name;
  }
}

TEST(BuiltinTest, AppendixDSequencesStartAndEndAtHome) {
  for (std::string_view name : {"D.1", "D.2", "D.3", "D.4"}) {
    const auto trajectory = make_builtin(name);
    EXPECT_TRUE(near(trajectory->sample(0.0).position, Xyza::Zero(), 0.0)) << name;
    EXPECT_TRUE(near(trajectory->sample(1e9).position, Xyza::Zero(), 0.0)) << name;
  }
}

TEST(BuiltinTest, AppendixDDerivativesMatchFiniteDifferences) {
  for (std::string_view name : {"D.1", "D.2", "D.3", "D.4"}) {
    const auto trajectory = make_builtin(name);
    expect_derivatives_match_finite_differences(*trajectory,
                                                arrival_times(as_quintic(*trajectory)));
  }
}

TEST(BuiltinTest, UnknownNameThrowsListingValidNames) {
  try {
    make_builtin("D.5");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find("\"D.5\""), std::string::npos) << what;
    for (std::string_view name : builtin_names()) {
      EXPECT_NE(what.find(name), std::string::npos) << what;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// PickAndPlace (spec §5.2)
// ---------------------------------------------------------------------------------------------

class PickAndPlaceTest : public ::testing::Test {
 protected:
  std::vector<double> move_boundaries() const {
    std::vector<double> times;
    for (std::size_t k = 0; k < PickAndPlace::kStopCount; ++k) {
      const double stop_start = k * (params.dwell_time_s + params.move_time_s);
      times.push_back(stop_start + params.dwell_time_s);
      times.push_back(stop_start + params.dwell_time_s + params.move_time_s);
    }
    return times;
  }
  double mid_move_time(std::size_t k) const {
    return k * (params.dwell_time_s + params.move_time_s) + params.dwell_time_s +
           params.move_time_s / 2;
  }

  PickAndPlaceParams params;
  PickAndPlace cycle{params};
};

TEST_F(PickAndPlaceTest, DefaultsMatchTheSpec) {
  EXPECT_EQ(params.apex_height_m, 0.020);
  EXPECT_EQ(params.move_time_s, 0.25);
  EXPECT_EQ(params.dwell_time_s, 0.05);
  EXPECT_NEAR(cycle.duration_s(), 4 * (0.25 + 0.05), 1e-15);
  const std::vector<Xyza> stops = cycle.stop_points();
  ASSERT_EQ(stops.size(), 4u);
  EXPECT_TRUE(near(stops[0], Xyza(-0.05, -0.05, 0, 0), 0.0));
  EXPECT_TRUE(near(stops[1], Xyza(0.05, -0.05, 0, 0), 0.0));
  EXPECT_TRUE(near(stops[2], Xyza(0.05, 0.05, 0, 0), 0.0));
  EXPECT_TRUE(near(stops[3], Xyza(-0.05, 0.05, 0, 0), 0.0));
  const std::vector<Xyza> apexes = cycle.apex_points();
  ASSERT_EQ(apexes.size(), 4u);
  EXPECT_TRUE(near(apexes[0], Xyza(0.0, -0.05, 0.02, 0), 0.0));
  EXPECT_TRUE(near(apexes[3], Xyza(-0.05, 0.0, 0.02, 0), 0.0));
}

TEST_F(PickAndPlaceTest, StartsAndEndsAtPick1AtRest) {
  const Xyza pick1(-0.05, -0.05, 0.0, 0.0);
  EXPECT_TRUE(near(cycle.sample(0.0).position, pick1, 0.0));
  EXPECT_TRUE(at_rest(cycle.sample(0.0)));
  EXPECT_TRUE(near(cycle.sample(cycle.duration_s()).position, pick1, 0.0));
  EXPECT_TRUE(at_rest(cycle.sample(cycle.duration_s())));
  // Arriving back: the end of the last move is at pick 1 with vanishing velocity.
  const CartesianSample arriving = cycle.sample(cycle.duration_s() - 1e-9);
  EXPECT_TRUE(near(arriving.position, pick1, 1e-12));
  EXPECT_LE(max_abs(arriving.velocity), 1e-9);
}

TEST_F(PickAndPlaceTest, RestsAtEachStopDuringItsDwell) {
  const std::vector<Xyza> stops = cycle.stop_points();
  for (std::size_t k = 0; k < 4; ++k) {
    const double stop_start = k * (params.dwell_time_s + params.move_time_s);
    for (double fraction : {0.0, 0.5, 0.99}) {
      const CartesianSample s = cycle.sample(stop_start + fraction * params.dwell_time_s);
      EXPECT_TRUE(near(s.position, stops[k], 1e-15)) << "stop " << k << " fraction " << fraction;
      EXPECT_TRUE(at_rest(s)) << "stop " << k;
    }
  }
}

TEST_F(PickAndPlaceTest, ReachesApexHeightAtMidMoveAboveChordMidpoint) {
  const std::vector<Xyza> apexes = cycle.apex_points();
  for (std::size_t k = 0; k < 4; ++k) {
    const CartesianSample s = cycle.sample(mid_move_time(k));
    EXPECT_TRUE(near(s.position, apexes[k], 1e-15)) << "move " << k;
    EXPECT_NEAR(s.velocity[2], 0.0, 1e-12) << "move " << k;  // top of the arc
  }
  double max_z = -1.0;
  double min_z = 1.0;
  for (int i = 0; i <= 100000; ++i) {
    const double z = cycle.sample(cycle.duration_s() * i / 100000.0).position[2];
    max_z = std::max(max_z, z);
    min_z = std::min(min_z, z);
  }
  EXPECT_LE(max_z, params.apex_height_m + 1e-15);  // the mid-move samples above reach it
  EXPECT_GT(max_z, params.apex_height_m - 1e-9);
  EXPECT_GE(min_z, 0.0 - 1e-17);  // never below the pick/place level
}

TEST_F(PickAndPlaceTest, StaysWithinTheSquareAndOnEachChord) {
  for (int i = 0; i <= 100000; ++i) {
    const double t = cycle.duration_s() * i / 100000.0;
    const Xyza p = cycle.sample(t).position;
    EXPECT_GE(p.x(), -0.05 - 1e-15) << t;
    EXPECT_LE(p.x(), 0.05 + 1e-15) << t;
    EXPECT_GE(p.y(), -0.05 - 1e-15) << t;
    EXPECT_LE(p.y(), 0.05 + 1e-15) << t;
    EXPECT_EQ(p[3], 0.0) << t;
  }
  // Move 0 (pick 1 → place 1) runs along x at y = −50 mm.
  for (double fraction : {0.1, 0.3, 0.7, 0.9}) {
    const double t = params.dwell_time_s + fraction * params.move_time_s;
    EXPECT_NEAR(cycle.sample(t).position.y(), -0.05, 1e-15);
    EXPECT_NEAR(cycle.sample(t).velocity.y(), 0.0, 1e-15);
  }
}

TEST_F(PickAndPlaceTest, DerivativesMatchFiniteDifferences) {
  expect_derivatives_match_finite_differences(cycle, move_boundaries());
}

TEST_F(PickAndPlaceTest, ParametersAreHonoured) {
  PickAndPlaceParams custom;
  custom.stops_xy_m = {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.03, 0.04),
                       Eigen::Vector2d(0.0, 0.08), Eigen::Vector2d(-0.03, 0.04)};
  custom.apex_height_m = 0.035;
  custom.move_time_s = 0.4;
  custom.dwell_time_s = 0.0;
  const PickAndPlace custom_cycle(custom, "custom");
  EXPECT_EQ(custom_cycle.name(), "custom");
  EXPECT_NEAR(custom_cycle.duration_s(), 1.6, 1e-15);
  // Mid-move 0: above (0.015, 0.02) at the apex height; peak chord speed is π/2 · D/2 · 1.875/T.
  const CartesianSample apex = custom_cycle.sample(0.2);
  EXPECT_TRUE(near(apex.position, Xyza(0.015, 0.02, 0.035, 0.0), 1e-15));
  const double chord_speed = apex.velocity.head<2>().norm();
  EXPECT_NEAR(chord_speed, 0.025 * std::numbers::pi * kQuinticPeakRate / 0.4, 1e-12);
  EXPECT_TRUE(near(custom_cycle.sample(0.4).position, Xyza(0.03, 0.04, 0, 0), 1e-15));
}

// ---------------------------------------------------------------------------------------------
// Repeated
// ---------------------------------------------------------------------------------------------

TEST(RepeatedTest, DurationIsWholeRepetitions) {
  EXPECT_EQ(Repeated(make_builtin("D.1"), 20.0).repetitions(), 10u);  // 2.0 s × 10
  EXPECT_NEAR(Repeated(make_builtin("D.1"), 20.0).duration_s(), 20.0, 1e-12);
  EXPECT_EQ(Repeated(make_builtin("D.1"), 20.5).repetitions(), 11u);
  EXPECT_NEAR(Repeated(make_builtin("D.1"), 20.5).duration_s(), 22.0, 1e-12);
  EXPECT_EQ(Repeated(make_builtin("D.1"), 0.0).repetitions(), 1u);
  EXPECT_EQ(Repeated(make_builtin("D.1"), 1.0).repetitions(), 1u);
  // 3 × 3.2 s and 24 / 1.2 s are not exact in binary; still whole numbers of repetitions.
  EXPECT_EQ(Repeated(make_builtin("D.2"), 3 * 3.2).repetitions(), 3u);
  EXPECT_EQ(Repeated(make_builtin("delta_pick_and_place"), 24.0).repetitions(), 20u);
  EXPECT_EQ(Repeated(make_builtin("D.4"), 25.0).repetitions(), 2u);
  EXPECT_EQ(Repeated(make_builtin("D.1"), 20.0).name(), "D.1 x10");
}

TEST(RepeatedTest, IsPeriodicWithTheBasePeriod) {
  const Repeated repeated(make_builtin("D.3"), 23.0);
  const double period = repeated.base().duration_s();
  std::mt19937 random(99);
  std::uniform_real_distribution<double> uniform(0.0, repeated.duration_s() - period);
  for (int i = 0; i < 1000; ++i) {
    const double t = uniform(random);
    const CartesianSample now = repeated.sample(t);
    const CartesianSample next = repeated.sample(t + period);
    EXPECT_TRUE(near(now.position, next.position, 1e-9)) << t;
    EXPECT_TRUE(near(now.velocity, next.velocity, 1e-8)) << t;
    EXPECT_TRUE(near(now.acceleration, next.acceleration, 1e-6)) << t;
    const CartesianSample base = repeated.base().sample(std::fmod(t, period));
    EXPECT_TRUE(near(now.position, base.position, 1e-9)) << t;
  }
}

TEST(RepeatedTest, IsContinuousAtTheSeams) {
  const Repeated repeated(make_builtin("delta_pick_and_place"), 5.0);
  const double period = repeated.base().duration_s();
  ASSERT_EQ(repeated.repetitions(), 5u);
  for (std::size_t k = 1; k < repeated.repetitions(); ++k) {
    const double seam = k * period;
    const CartesianSample left = repeated.sample(seam - 1e-7);
    const CartesianSample right = repeated.sample(seam + 1e-7);
    EXPECT_TRUE(near(left.position, right.position, 1e-12)) << "seam " << k;
    EXPECT_TRUE(near(left.velocity, right.velocity, 1e-9)) << "seam " << k;
    EXPECT_TRUE(near(left.acceleration, right.acceleration, 1e-3)) << "seam " << k;
    EXPECT_TRUE(near(repeated.sample(seam).position, repeated.base().sample(0).position, 1e-15));
  }
  const CartesianSample end = repeated.sample(repeated.duration_s() + 3.0);
  EXPECT_TRUE(at_rest(end));
  EXPECT_TRUE(near(end.position, repeated.base().sample(0).position, 0.0));
  EXPECT_EQ(end.time_s, repeated.duration_s() + 3.0);
}

TEST(RepeatedTest, SeamsOfAQuinticSequenceAreContinuousToo) {
  // D.1's last segment ends moving in α; its first starts moving in x, y.
  const Repeated repeated(make_builtin("D.1"), 6.0);
  for (double seam : {2.0, 4.0}) {
    const CartesianSample left = repeated.sample(seam - 1e-7);
    const CartesianSample right = repeated.sample(seam + 1e-7);
    EXPECT_TRUE(near(left.position, right.position, 1e-12)) << seam;
    EXPECT_TRUE(near(left.velocity, right.velocity, 1e-9)) << seam;
  }
}

// A closed loop that never stops: start and end coincide but the motion is not at rest.
class Circle final : public Trajectory {
 public:
  double duration_s() const override { return 1.0; }
  CartesianSample sample(double time_s) const noexcept override {
    const double angle = 2 * std::numbers::pi * std::clamp(time_s, 0.0, 1.0);
    CartesianSample s;
    s.time_s = time_s;
    s.position = Xyza(std::cos(angle), std::sin(angle), 0, 0) * 0.01;
    s.velocity = Xyza(-std::sin(angle), std::cos(angle), 0, 0) * 0.02 * std::numbers::pi;
    return s;
  }
  std::string_view name() const override { return "circle"; }
  std::vector<Xyza> key_points() const override { return {}; }
};

TEST(RepeatedTest, RejectsABaseThatIsNotClosedAtRest) {
  try {
    Repeated(std::make_unique<QuinticSequence>(
                 std::vector<Waypoint>{{Xyza::Zero(), 0}, {Xyza(0.1, 0, 0, 0), 1.0}}, "open"),
             10.0);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("\"open\" does not end where it starts"),
              std::string::npos)
        << error.what();
  }
  try {
    Repeated(std::make_unique<Circle>(), 10.0);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("\"circle\" does not start at rest"),
              std::string::npos)
        << error.what();
  }
}

TEST(RepeatedTest, RejectsBadArguments) {
  EXPECT_THROW(Repeated(nullptr, 10.0), std::invalid_argument);
  EXPECT_THROW(Repeated(make_builtin("D.1"), -1.0), std::invalid_argument);
  EXPECT_THROW(Repeated(make_builtin("D.1"), std::nan("")), std::invalid_argument);
  EXPECT_THROW(Repeated(make_builtin("D.1"), 1e300), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Bad input: every constructor check names what is wrong
// ---------------------------------------------------------------------------------------------

/// Runs `construct`, expects std::invalid_argument, and checks what() contains every fragment.
template <typename Construct>
void expect_invalid_argument(Construct construct, const std::vector<std::string>& fragments) {
  try {
    construct();
    ADD_FAILURE() << "no exception; expected one mentioning \"" << fragments.front() << "\"";
  } catch (const std::invalid_argument& error) {
    const std::string what = error.what();
    for (const std::string& fragment : fragments) {
      EXPECT_NE(what.find(fragment), std::string::npos)
          << "\"" << fragment << "\" not in: " << what;
    }
  }
}

std::vector<Waypoint> three_waypoints() {
  return {{Xyza::Zero(), 0.0}, {Xyza(0.1, 0, 0, 0), 0.5}, {Xyza(0.0, 0.1, 0, 0), 0.5}};
}

TEST(InvalidInputTest, NanOrInfiniteCoordinateNamesTheWaypoint) {
  auto waypoints = three_waypoints();
  waypoints[2].offset[1] = std::nan("");
  expect_invalid_argument(
      [&] {
        QuinticSequence{waypoints, "seq"};
      },
      {"\"seq\"", "waypoint 2", "offset y is not finite"});
  waypoints = three_waypoints();
  waypoints[0].offset[3] = kInfinity;
  expect_invalid_argument([&] { QuinticSequence{waypoints}; }, {"waypoint 0", "alpha"});
}

TEST(InvalidInputTest, BadSegmentTimeNamesTheWaypoint) {
  for (double bad : {0.0, -0.1, std::nan(""), kInfinity}) {
    auto waypoints = three_waypoints();
    waypoints[1].segment_time_s = bad;
    expect_invalid_argument([&] { QuinticSequence{waypoints}; },
                            {"waypoint 1", "segment_time_s must be > 0 and finite"});
  }
  auto waypoints = three_waypoints();
  waypoints[2].segment_time_s = 1e308;
  waypoints[1].segment_time_s = 1e308;
  expect_invalid_argument([&] { QuinticSequence{waypoints}; }, {"waypoint 2", "overflows"});
}

TEST(InvalidInputTest, FirstWaypointSegmentTimeIsIgnored) {
  auto waypoints = three_waypoints();
  waypoints[0].segment_time_s = std::nan("");
  EXPECT_NO_THROW(QuinticSequence{waypoints});
}

TEST(InvalidInputTest, FewerThanTwoWaypoints) {
  expect_invalid_argument(
      [] {
        QuinticSequence({{Xyza::Zero(), 0.0}});
      },
      {"at least 2 waypoints, got 1"});
  expect_invalid_argument([] { QuinticSequence(std::vector<Waypoint>{}); },
                          {"at least 2 waypoints, got 0"});
}

TEST(InvalidInputTest, UnknownBuiltinName) {
  expect_invalid_argument([] { make_builtin("d.1"); }, {"\"d.1\"", "D.1, D.2, D.3, D.4"});
  expect_invalid_argument([] { make_builtin(""); }, {"\"\"", "delta_pick_and_place"});
}

TEST(InvalidInputTest, BadPickAndPlaceParameters) {
  PickAndPlaceParams params;
  params.stops_xy_m[2].x() = std::nan("");
  expect_invalid_argument([&] { PickAndPlace{params}; }, {"stops_xy_m[2] (pick 2)", "finite"});

  params = PickAndPlaceParams{};
  params.stops_xy_m[0] = params.stops_xy_m[3];
  expect_invalid_argument([&] { PickAndPlace{params}; },
                          {"stops_xy_m[3] (place 2)", "stops_xy_m[0] (pick 1)", "coincide"});

  params = PickAndPlaceParams{};
  params.apex_height_m = -0.01;
  expect_invalid_argument([&] { PickAndPlace{params}; }, {"apex_height_m", "-0.01"});

  params = PickAndPlaceParams{};
  params.move_time_s = 0.0;
  expect_invalid_argument([&] { PickAndPlace{params}; }, {"move_time_s must be > 0"});

  params = PickAndPlaceParams{};
  params.dwell_time_s = std::nan("");
  expect_invalid_argument([&] { PickAndPlace{params}; }, {"dwell_time_s"});

  params = PickAndPlaceParams{};
  params.apex_height_m = 0.0;  // a flat path is legitimate
  EXPECT_NO_THROW(PickAndPlace{params});
}

// ---------------------------------------------------------------------------------------------
// Real-time path: sample() allocates nothing
// ---------------------------------------------------------------------------------------------

TEST(RealTimeTest, AllocationCounterWorks) {
  const std::size_t before = pkm::testing::allocation_count();
  void* memory = ::operator new(64);
  ::operator delete(memory);
  EXPECT_EQ(pkm::testing::allocation_count(), before + 1);
}

TEST(RealTimeTest, SampleDoesNotAllocate) {
  std::vector<std::unique_ptr<Trajectory>> trajectories;
  for (std::string_view name : builtin_names()) trajectories.push_back(make_builtin(name));
  trajectories.push_back(std::make_unique<Repeated>(make_builtin("D.4"), 40.0));
  trajectories.push_back(std::make_unique<Repeated>(make_builtin("delta_pick_and_place"), 40.0));

  for (const auto& trajectory : trajectories) {
    const Trajectory& reference = *trajectory;
    const double span = reference.duration_s() + 2.0;  // also before the start and after the end
    double checksum = 0.0;
    const std::size_t before = pkm::testing::allocation_count();
    for (int i = 0; i < 10000; ++i) {
      const CartesianSample s = reference.sample(-1.0 + span * i / 9999.0);
      checksum += s.position.sum() + s.velocity.sum() + s.acceleration.sum();
    }
    const std::size_t after = pkm::testing::allocation_count();
    EXPECT_EQ(after, before) << reference.name();
    EXPECT_TRUE(std::isfinite(checksum)) << reference.name();
  }
}

}  // namespace
}  // namespace pkm::trajectory
