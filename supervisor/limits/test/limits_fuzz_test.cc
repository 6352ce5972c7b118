// Property test of the limit checker's promise (limits.h), on random states, efforts, limits and
// seq streams across the four robots, with extremes in any entry (±1e308, ±DBL_MAX, denormals,
// ±Inf, NaN, −0), wrong sizes, huge seq jumps, seq wrap-around and repeated seqs:
//
//   every check_effort output is finite and within the effort limits, the rate limits from the
//   last output and the internal-force bounds at the last state's pose — or the result is a
//   trip and the output is all zeros;
//
// checked here with this file's own model of the checker's state (last seqs, last output, the
// kinematics of the last state), not with the library's verdicts. It also checks that a state
// trips exactly when one of its bounds is broken, that a sample is rejected exactly when its seq
// is old, and (when built with pkm_testing) that no real-time call allocates.
//
// Fixed seed, printed; PKM_FUZZ_SEED=<n> runs another one. Built twice: limits_fuzz_test, and
// limits_fuzz_asan_test under AddressSanitizer + UndefinedBehaviorSanitizer (no allocation
// counting there: pkm_testing's malloc replacement and ASan's allocator exclude each other).
#include <array>
#include <cfloat>
#include <cinttypes>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <iterator>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "pkm/robots/catalogue.h"
#include "pkm/supervisor/limits.h"
#ifdef PKM_COUNT_ALLOCATIONS
#include "pkm/testing/allocation_counter.h"
#endif

namespace pkm::supervisor {
namespace {

constexpr std::uint64_t kDefaultSeed = 20151208;  // any fixed value: the run is reproducible
constexpr int kCyclesPerRobot = 30'000;           // 4 robots: 120 000 states, 240 000 efforts
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint64_t kSeqMax = std::numeric_limits<std::uint64_t>::max();

std::uint64_t seed() {
  const char* env = std::getenv("PKM_FUZZ_SEED");
  return env != nullptr ? std::strtoull(env, nullptr, 0) : kDefaultSeed;
}

/// Allocations made inside the real-time calls only (the test's own bookkeeping may allocate).
struct RealTimeAllocations {
  std::size_t count = 0;
  template <typename Call>
  decltype(auto) operator()(Call&& call) {
#ifdef PKM_COUNT_ALLOCATIONS
    const testing::AllocationScope scope;
    decltype(auto) result = call();
    count += scope.allocations();
    return result;
#else
    return call();
#endif
  }
};

class Fuzzer {
 public:
  Fuzzer(const robots::ParallelRobot& robot, std::uint64_t seed)
      : robot_(robot),
        n_(robot.num_actuators()),
        m_(robot.num_dof()),
        dt_(1.0 / robot.description().control_rate_hz),
        rng_(seed) {}

  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
  int integer(int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng_); }
  std::uint64_t seq_jump() {
    return std::uniform_int_distribution<std::uint64_t>(2, 1ULL << 40)(rng_);
  }

  /// Anything a broken sender or a bit flip can produce.
  double extreme() {
    static constexpr double kValues[] = {1e308,
                                         -1e308,
                                         DBL_MAX,
                                         -DBL_MAX,
                                         kInf,
                                         -kInf,
                                         std::numeric_limits<double>::quiet_NaN(),
                                         4.9e-324,
                                         -4.9e-324,
                                         2.2e-308,
                                         1e-310,
                                         -0.0,
                                         0.0,
                                         1e154,
                                         -1e200};
    return kValues[integer(0, std::size(kValues) - 1)];
  }
  template <typename Vector>
  void corrupt(Vector& v, double p) {
    for (int i = 0; i < v.size(); ++i)
      if (chance(p)) v[i] = extreme();
  }
  /// A wrong size for a vector of `size` entries, within the bounded type's capacity.
  int wrong_size(int size, int capacity) {
    int s = size;
    while (s == size) s = integer(0, capacity);
    return s;
  }

  Limits random_limits() {
    Limits l = default_limits(robot_);
    const JointVector nominal = robot_.effort_limits();
    for (int i = 0; i < n_; ++i) {
      const double r = uniform(0.0, 1.0);
      l.effort_max[i] = r < 0.05  ? 1e-300
                        : r < 0.1 ? 1e300
                                  : nominal[i] * std::pow(10.0, uniform(-2.0, 1.0));
      l.effort_rate_max[i] =
          chance(0.4) ? kInf : l.effort_max[i] * std::pow(10.0, uniform(-3.0, 0.5)) / dt_;
      l.q_dot_max[i] = chance(0.5) ? kInf : uniform(0.5, 30.0);
    }
    l.effort_action = chance(0.5) ? Action::kSaturate : Action::kTrip;
    l.effort_rate_action = chance(0.7) ? Action::kSaturate : Action::kTrip;
    const double joint_choice = uniform(0.0, 1.0);
    if (joint_choice < 0.3) {  // tight around home
      const JointVector home = robot_.inverse_geometry(robot_.home_pose());
      for (int i = 0; i < n_; ++i) {
        l.q_min[i] = home[i] - uniform(0.02, 0.5);
        l.q_max[i] = home[i] + uniform(0.02, 0.5);
      }
    } else if (joint_choice < 0.5) {
      l.q_min.setConstant(-kInf);
      l.q_max.setConstant(kInf);
    }
    const double shape = uniform(0.0, 1.0);
    const Eigen::Vector3d home_P = robot_.platform_position(robot_.home_pose());
    if (shape < 0.25) {
      l.workspace.shape = Workspace::Shape::kNone;
    } else if (shape < 0.5) {
      l.workspace.shape = Workspace::Shape::kCylinder;
      l.workspace.cylinder_center_xy = home_P.head<2>();
      l.workspace.cylinder_radius = uniform(0.02, 0.3);
      l.workspace.z_min = home_P.z() - uniform(0.0, 0.2);
      l.workspace.z_max = home_P.z() + uniform(0.0, 0.2);
    }  // else the default box
    l.project_internal_forces = chance(0.5);
    l.internal_force_norm_max = chance(0.4) ? kInf : uniform(1e-3, 1.0) * l.effort_max.norm();
    l.internal_force_component_max =
        chance(0.5) ? kInf : uniform(1e-3, 1.0) * l.effort_max.minCoeff();
    l.internal_force_action = chance(0.5) ? Action::kSaturate : Action::kTrip;
    return l;
  }

  /// A pose in the verified box enlarged by 30 % on each side: some are outside the workspace,
  /// a few out of reach.
  PoseVector random_pose() {
    const auto& d = robot_.description();
    Xyza offset = Xyza::Zero();
    for (int a = 0; a < 4; ++a) {
      const double span = d.workspace_max[a] - d.workspace_min[a];
      if (span > 0)
        offset[a] = uniform(d.workspace_min[a] - 0.3 * span, d.workspace_max[a] + 0.3 * span);
    }
    return robot_.pose_from_offset(offset);
  }

  /// The checker's state as this test understands limits.h.
  struct Model {
    bool has_state = false;
    std::uint64_t state_seq = 0;
    bool has_kinematics = false;
    JointMatrix internal_projector;  // I − R at the last state's pose
    bool has_effort_seq = false;
    std::uint64_t effort_seq = 0;
    bool has_last = false;
    JointVector last;
  };

  /// The plant's counter: mostly +1 from the last accepted state, sometimes repeated, going
  /// back, jumping far ahead, or to the end of the range (where +1 wraps to 0).
  std::uint64_t next_state_seq(std::uint64_t last) {
    const double r = uniform(0.0, 1.0);
    if (r < 0.90) return last + 1;  // wraps at kSeqMax: a jump back in time
    if (r < 0.94) return last;      // repeated
    if (r < 0.98) return last - std::min<std::uint64_t>(last, integer(1, 5));
    if (r < 0.995) return last + seq_jump();
    if (r < 0.998) return kSeqMax - integer(0, 3);
    return integer(0, 3);
  }
  std::uint64_t effort_seq(std::uint64_t state_seq, std::uint64_t last_effort_seq) {
    const double r = uniform(0.0, 1.0);
    if (r < 0.85) return state_seq;
    if (r < 0.90) return state_seq - std::min<std::uint64_t>(state_seq, integer(1, 3));  // stale
    if (r < 0.92) return state_seq + integer(1, 3);  // answers a state not checked yet
    if (r < 0.94) return last_effort_seq - std::min<std::uint64_t>(last_effort_seq, 1);
    if (r < 0.98) return last_effort_seq;
    if (r < 0.995) return state_seq + seq_jump();
    return chance(0.5) ? kSeqMax : 0;
  }
  /// A stream that jumped far ahead (or to the end of the range) rejects everything older until
  /// a reset: the supervisor's restart after such a trip.
  bool stuck(const Model& model) const {
    return (model.has_effort_seq && model.effort_seq > model.state_seq + 16) ||
           model.state_seq > kSeqMax - 16;
  }

  /// An effort: mostly a controller's (near the last output, or anywhere up to three times the
  /// limits), with sometimes an internal-force spike, extremes, or a wrong size.
  JointVector random_effort(const Limits& l, const Model& model) {
    if (chance(0.02)) {
      JointVector v = JointVector::Constant(wrong_size(n_, kMaxActuators), 1.0);
      corrupt(v, 0.3);
      return v;
    }
    JointVector tau(n_);
    const double kind = uniform(0.0, 1.0);
    for (int i = 0; i < n_; ++i) {
      if (kind < 0.5 && model.has_last) {  // a smooth controller: about a rate step away
        const double step = l.effort_rate_max[i] * dt_;
        tau[i] = model.last[i] +
                 uniform(-1.2, 1.2) * (std::isfinite(step) ? step : 0.05 * l.effort_max[i]);
      } else {
        tau[i] = uniform(-1.0, 1.0) * (kind < 0.8 ? 1.0 : 3.0) * l.effort_max[i];
      }
    }
    if (model.has_kinematics && robot_.is_redundant()) {
      const JointMatrix& internal_projector = model.internal_projector;
      if (chance(0.6)) tau -= internal_projector * tau;  // a projecting controller
      if (chance(0.3)) {
        JointVector w(n_);
        for (int i = 0; i < n_; ++i) w[i] = uniform(-1.0, 1.0);
        const JointVector spike = internal_projector * w;
        // Up to twice the bound (or, with the bound off, of the order of the efforts).
        const double scale = std::isfinite(l.internal_force_norm_max) ? l.internal_force_norm_max
                                                                      : l.effort_max.norm();
        if (spike.norm() > 0) tau += uniform(0.0, 2.0) * scale / spike.norm() * spike;
      }
      for (int i = 0; i < n_; ++i)
        if (!std::isfinite(tau[i])) tau[i] = uniform(-1.0, 1.0);  // an infinite bound above
    }
    if (chance(0.1)) corrupt(tau, 0.3);
    return tau;
  }

  struct Stats {
    std::int64_t efforts = 0, passed = 0, modified = 0, trips = 0, rejected = 0;
    std::array<std::int64_t, 16> first_trip_by_check{};  // indexed by Check
    std::int64_t output_verification_trips = 0;  // step 8 caught what the stages let through
    std::size_t allocations = 0;
  };

  void run(int cycles, Stats& stats) {
    RealTimeAllocations rt;
    Limits limits = random_limits();
    LimitChecker checker(robot_, limits, dt_);
    Model model;
    JointVector out, buffer;
    for (int cycle = 0; cycle < cycles; ++cycle) {
      if (cycle % 1500 == 0 && cycle > 0) {  // new limits, new checker
        limits = random_limits();
        checker = LimitChecker(robot_, limits, dt_);
        model = Model();
      }
      if (chance(0.002) || (stuck(model) && chance(0.1))) {
        rt([&] { return (checker.reset(), 0); });
        model = Model();
      }

      // --- the state ---
      const std::uint64_t state_seq = next_state_seq(model.state_seq);
      PoseVector X = random_pose();
      JointVector q, q_dot = JointVector::Zero(n_);
      if (robot_.try_inverse_geometry(X, q) != robots::GeometryStatus::kOk) {
        q.resize(n_);
        for (int i = 0; i < n_; ++i) q[i] = uniform(-3.0, 3.0);
      }
      for (int i = 0; i < n_; ++i) {
        q[i] += uniform(-0.05, 0.05);
        q_dot[i] = uniform(-20.0, 20.0);
      }
      if (chance(0.05)) corrupt(q, 0.3);
      if (chance(0.05)) corrupt(q_dot, 0.3);
      if (chance(0.05)) corrupt(X, 0.3);
      if (chance(0.01)) q.resize(wrong_size(n_, kMaxActuators));
      if (chance(0.01)) q_dot.resize(wrong_size(n_, kMaxActuators));
      if (chance(0.01)) X.resize(wrong_size(m_, kMaxDof));

      const CheckResult& s =
          rt([&]() -> const CheckResult& { return checker.check_state(state_seq, q, q_dot, X); });
      check_state_result(limits, model, state_seq, q, q_dot, X, s, checker);

      // --- its efforts ---
      const int efforts = integer(1, 3);
      for (int e = 0; e < efforts; ++e) {
        if (chance(0.03)) {
          JointVector applied(n_);
          for (int i = 0; i < n_; ++i) applied[i] = uniform(-1.5, 1.5) * limits.effort_max[i];
          if (chance(0.3)) corrupt(applied, 0.5);
          if (chance(0.1)) applied.resize(wrong_size(n_, kMaxActuators));
          const bool accepted = rt([&] { return checker.set_last_output(applied); });
          const bool valid = applied.size() == n_ && applied.allFinite();
          ASSERT_EQ(accepted, valid);
          if (valid) model.last = applied, model.has_last = true;
        }
        const std::uint64_t seq = effort_seq(state_seq, model.effort_seq);
        const JointVector tau = random_effort(limits, model);
        const bool aliased = chance(0.1);
        buffer = tau;
        const CheckResult& r = rt([&]() -> const CheckResult& {
          return aliased ? checker.check_effort(seq, buffer, buffer)
                         : checker.check_effort(seq, tau, out);
        });
        if (aliased) out = buffer;
        ++stats.efforts;
        stats.passed += !r.tripped;
        stats.modified += !r.tripped && r.modified;
        stats.trips += r.tripped && !r.rejected;
        stats.rejected += r.rejected;
        if (r.first_trip >= 0) {
          ++stats.first_trip_by_check[static_cast<int>(r.verdicts[r.first_trip].check)];
          stats.output_verification_trips += r.verdicts[r.first_trip].input == Input::kOutput;
        }
        check_effort_result(limits, model, seq, tau, out, r);
        if (::testing::Test::HasFatalFailure()) return;
      }
      if (::testing::Test::HasFatalFailure()) return;
    }
    stats.allocations = rt.count;
  }

 private:
  void check_state_result(const Limits& l, Model& model, std::uint64_t seq, const JointVector& q,
                          const JointVector& q_dot, const PoseVector& X, const CheckResult& s,
                          const LimitChecker& checker) {
    ASSERT_LE(s.count, kMaxVerdicts);
    ASSERT_EQ(s.tripped, s.count + s.overflow > 0) << "every state verdict trips";
    if (model.has_state && seq < model.state_seq) {
      ASSERT_TRUE(s.rejected) << "state seq " << seq << " after " << model.state_seq;
      ASSERT_EQ(s.count, 1);
      ASSERT_EQ(s.verdicts[0].check, Check::kOutOfOrderSeq);
      return;  // dropped unread: nothing changes
    }
    ASSERT_FALSE(s.rejected);
    model.has_state = true;
    model.state_seq = seq;

    // An independent reading of every state bound.
    const bool q_ok = q.size() == n_ && q.allFinite();
    const bool q_dot_ok = q_dot.size() == n_ && q_dot.allFinite();
    const bool X_ok = X.size() == m_ && X.allFinite();
    bool broken = !q_ok || !q_dot_ok || !X_ok;
    if (q_ok)
      for (int i = 0; i < n_; ++i) broken |= q[i] < l.q_min[i] || q[i] > l.q_max[i];
    if (q_dot_ok)
      for (int i = 0; i < n_; ++i) broken |= std::abs(q_dot[i]) > l.q_dot_max[i];
    model.has_kinematics = false;
    if (X_ok) {
      const Eigen::Vector3d P = robot_.platform_position(X);
      const Workspace& w = l.workspace;
      if (w.shape == Workspace::Shape::kBox)
        broken |= (P.array() < w.box_min.array()).any() || (P.array() > w.box_max.array()).any();
      if (w.shape == Workspace::Shape::kCylinder)
        broken |= std::hypot(P.x() - w.cylinder_center_xy.x(), P.y() - w.cylinder_center_xy.y()) >
                      w.cylinder_radius ||
                  P.z() < w.z_min || P.z() > w.z_max;
      robots::Kinematics k;
      if (robot_.try_kinematics_from_pose(X, PoseVector::Zero(m_), k) ==
          robots::GeometryStatus::kOk) {
        JointMatrix R;
        robot_.internal_force_projector(k, R);
        model.internal_projector = JointMatrix::Identity(n_, n_) - R;
        model.has_kinematics = model.internal_projector.allFinite();
      }
      broken |= !model.has_kinematics;
    }
    ASSERT_EQ(s.tripped, broken) << "state seq " << seq;
    ASSERT_EQ(checker.has_kinematics(), model.has_kinematics);
  }

  void check_effort_result(const Limits& l, Model& model, std::uint64_t seq, const JointVector& tau,
                           const JointVector& out, const CheckResult& r) {
    ASSERT_LE(r.count, kMaxVerdicts);
    ASSERT_EQ(out.size(), n_);
    const bool old = (model.has_state && seq < model.state_seq) ||
                     (model.has_effort_seq && seq < model.effort_seq);
    ASSERT_EQ(r.rejected, old) << "effort seq " << seq << ", state " << model.state_seq
                               << ", last effort " << model.effort_seq;
    if (r.tripped || r.rejected) {
      ASSERT_TRUE(r.tripped);
      ASSERT_TRUE((out.array() == 0.0).all()) << "a trip outputs zeros";
      ASSERT_GE(r.first_trip, 0);
      ASSERT_TRUE(r.verdicts[r.first_trip].tripped);
      if (r.rejected) return;  // dropped unread: nothing changes
      model.effort_seq = seq, model.has_effort_seq = true;
      model.last = JointVector::Zero(n_), model.has_last = true;
      return;
    }
    model.effort_seq = seq, model.has_effort_seq = true;

    // The promise, on the output itself.
    ASSERT_TRUE(model.has_kinematics) << "no effort passes without the state's kinematics";
    ASSERT_TRUE(tau.size() == n_ && tau.allFinite()) << "a bad input passed";
    ASSERT_TRUE(out.allFinite());
    for (int i = 0; i < n_; ++i) {
      ASSERT_LE(std::abs(out[i]), l.effort_max[i]) << "actuator " << i;
      if (model.has_last) {
        ASSERT_LE(std::abs(out[i] - model.last[i]), l.effort_rate_max[i] * dt_)
            << "actuator " << i << ": " << model.last[i] << " -> " << out[i];
      }
    }
    if (robot_.is_redundant()) {
      const JointVector internal = model.internal_projector * out;
      // Rounding only: this file computes (I − R)Γ with the same robot functions.
      const double slack = 1e-12 * (1.0 + out.norm());
      ASSERT_LE(internal.norm(), l.internal_force_norm_max * (1 + 1e-12) + slack);
      ASSERT_LE(internal.cwiseAbs().maxCoeff(),
                l.internal_force_component_max * (1 + 1e-12) + slack);
    }
    if (r.count == 0 && r.overflow == 0 && !l.project_internal_forces) {
      ASSERT_TRUE(out == tau) << "no verdict, no change";
    }
    if (!r.modified) {
      ASSERT_TRUE(out == tau);
    }
    model.last = out, model.has_last = true;
  }

  const robots::ParallelRobot& robot_;
  int n_, m_;
  double dt_;
  std::mt19937_64 rng_;
};

class LimitsFuzzTest : public ::testing::TestWithParam<std::string_view> {};

TEST_P(LimitsFuzzTest, EveryOutputIsWithinAllLimitsOrATripWithZeros) {
  const robots::ParallelRobot robot = robots::make_robot(GetParam());
  const std::uint64_t robot_seed = seed() ^ std::hash<std::string_view>{}(GetParam());
  std::printf("[seed] limits fuzz %s: PKM_FUZZ_SEED=%" PRIu64 " (robot stream %" PRIu64 ")\n",
              std::string(GetParam()).c_str(), seed(), robot_seed);
  Fuzzer fuzzer(robot, robot_seed);
  Fuzzer::Stats stats;
  fuzzer.run(kCyclesPerRobot, stats);
  if (HasFatalFailure()) return;
  std::printf("[figure] %s: %d states, %" PRId64 " efforts: %" PRId64 " passed (%" PRId64
              " modified), %" PRId64 " tripped, %" PRId64 " rejected\n",
              std::string(GetParam()).c_str(), kCyclesPerRobot, stats.efforts, stats.passed,
              stats.modified, stats.trips, stats.rejected);
  std::printf("[figure] %s: first tripping verdict:", std::string(GetParam()).c_str());
  for (int c = 0; c < static_cast<int>(stats.first_trip_by_check.size()); ++c)
    if (stats.first_trip_by_check[c] > 0)
      std::printf(" %s %" PRId64, std::string(to_string(static_cast<Check>(c))).c_str(),
                  stats.first_trip_by_check[c]);
  std::printf("; by the output verification: %" PRId64 "\n", stats.output_verification_trips);
  // Every branch of the promise must have been exercised for the property to mean anything.
  EXPECT_GT(stats.passed, stats.efforts / 20);
  EXPECT_GT(stats.modified, stats.efforts / 50);
  EXPECT_GT(stats.trips, stats.efforts / 20);
  EXPECT_GT(stats.rejected, stats.efforts / 50);
#ifdef PKM_COUNT_ALLOCATIONS
  EXPECT_EQ(stats.allocations, 0u) << "the real-time calls allocated";
#endif
}

INSTANTIATE_TEST_SUITE_P(limits, LimitsFuzzTest, ::testing::ValuesIn(robots::robot_names()),
                         [](const auto& test) { return std::string(test.param); });

}  // namespace
}  // namespace pkm::supervisor
