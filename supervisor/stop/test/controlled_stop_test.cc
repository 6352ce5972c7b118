// The controlled stops against the simulated plant of the scenario files: each robot is driven
// by its experiment's law until it moves fast, then the supervisor's stop takes over.
#include "pkm/supervisor/controlled_stop.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pkm/controllers/parameters.h"
#include "pkm/robots/catalogue.h"
#include "pkm/scenarios/scenario.h"
#include "pkm/sim/loop_parts.h"
#include "pkm/testing/allocation_counter.h"
#include "pkm/trajectory/builtin.h"

namespace pkm::supervisor {
namespace {

constexpr double kDeg = M_PI / 180.0;

// --- StopProfile --------------------------------------------------------------------------------

StopLimits limits(double D, double J, double Dw, double Jw) {
  return {D, J, Dw, Jw};
}

// Samples the profile densely and checks what must hold for any start state: continuity of x, ẋ
// and ẍ (bounded jerk means a C² reference), |ẍ| ≤ max(D, |ẍ0|), |x⃛| ≤ J, rest at the predicted
// time, and the analytic excursion equal to the sampled one.
void expect_bounded_stop(const Xyza& v0, const Xyza& a0, const StopLimits& lim) {
  const Xyza x0(0.01, -0.02, 0.03, 0.1);
  const StopProfile p(x0, v0, a0, lim);
  ASSERT_TRUE(p.valid());
  const double T = p.stopping_time_s(), h = 1e-5;
  const Xyza D(lim.max_deceleration, lim.max_deceleration, lim.max_deceleration,
               lim.max_angular_deceleration);
  const Xyza J(lim.max_jerk, lim.max_jerk, lim.max_jerk, lim.max_angular_jerk);
  Xyza sampled_excursion = Xyza::Zero();
  double sampled_distance = 0;
  auto previous = p.sample(0.0);
  EXPECT_LT((previous.position - x0).norm(), 1e-15);
  EXPECT_LT((previous.velocity - v0).norm(), 1e-15);
  EXPECT_LT((previous.acceleration - a0).norm(), 1e-15);
  for (double t = h; t <= T + 10 * h; t += h) {
    const auto s = p.sample(t);
    for (int a = 0; a < 4; ++a) {
      // Taylor over one step with |x⃛| ≤ J: what is left after the lower orders is O(J h³/6),
      // O(J h²/2), O(J h): x, ẋ, ẍ are continuous and consistent with each other.
      const double x = previous.position[a], v = previous.velocity[a],
                   acc = previous.acceleration[a], tol = 1e-12;
      EXPECT_LE(std::abs(s.position[a] - x - v * h - acc * h * h / 2), J[a] * h * h * h / 6 + tol)
          << "axis " << a << " t " << t;
      EXPECT_LE(std::abs(s.velocity[a] - v - acc * h), J[a] * h * h / 2 + tol)
          << "axis " << a << " t " << t;
      EXPECT_LE(std::abs(s.acceleration[a] - acc), J[a] * h * (1 + 1e-9))
          << "axis " << a << " t " << t;  // |jerk| ≤ J
      EXPECT_LE(std::abs(s.acceleration[a]), std::max(D[a], std::abs(a0[a])) * (1 + 1e-12));
      sampled_excursion[a] = std::max(sampled_excursion[a], std::abs(s.position[a] - x0[a]));
    }
    sampled_distance = std::max(sampled_distance, (s.position - x0).head<3>().norm());
    previous = s;
  }
  const auto rest = p.sample(T);
  EXPECT_EQ(rest.velocity, Xyza::Zero());
  EXPECT_EQ(rest.acceleration, Xyza::Zero());
  EXPECT_EQ(rest.position, p.final_position());
  EXPECT_EQ(p.sample(T + 1.0).position, p.final_position());
  for (int a = 0; a < 4; ++a) {
    EXPECT_NEAR(p.excursion()[a], sampled_excursion[a], 1e-9) << "axis " << a;
    EXPECT_LE(p.axis_stopping_time_s(a), T);
  }
  EXPECT_GE(p.stopping_distance_m(), sampled_distance - 1e-9);
}

TEST(StopProfile, FromConstantSpeedIsTheSymmetricJerkLimitedTrapezoid) {
  // Without initial acceleration the profile is symmetric: T = v/D + D/J when v ≥ D²/J and
  // T = 2√(v/J) below, and the distance is v·T/2 either way.
  const StopProfile wide(Xyza::Zero(), Xyza(1.0, 0, 0, 0), Xyza::Zero(), limits(10, 500, 1, 1));
  EXPECT_NEAR(wide.stopping_time_s(), 1.0 / 10 + 10.0 / 500, 1e-12);
  EXPECT_NEAR(wide.stopping_distance_m(), 1.0 * 0.12 / 2, 1e-12);
  EXPECT_NEAR(wide.final_position()[0], 0.06, 1e-12);
  const StopProfile narrow(Xyza::Zero(), Xyza(0, -0.1, 0, 0), Xyza::Zero(), limits(10, 500, 1, 1));
  const double T = 2 * std::sqrt(0.1 / 500);
  EXPECT_NEAR(narrow.stopping_time_s(), T, 1e-12);
  EXPECT_NEAR(narrow.final_position()[1], -0.1 * T / 2, 1e-12);
  const StopProfile turn(Xyza::Zero(), Xyza(0, 0, 0, 3.0), Xyza::Zero(), limits(1, 1, 30, 1000));
  EXPECT_NEAR(turn.stopping_time_s(), 3.0 / 30 + 30.0 / 1000, 1e-12);  // α uses the angular pair
  EXPECT_NEAR(turn.stopping_angle_rad(), 3.0 * 0.13 / 2, 1e-12);
}

TEST(StopProfile, RespectsItsBoundsFromAnyMovingState) {
  const StopLimits lim = limits(20, 1000, 100, 5000);
  // Plain braking, still accelerating, acceleration beyond the limit, an opposing acceleration
  // strong enough to reverse the axis, and the triangular (low-speed) case.
  expect_bounded_stop(Xyza(1.2, -0.6, 0.3, 4.0), Xyza::Zero(), lim);
  expect_bounded_stop(Xyza(1.2, -0.6, 0.3, 4.0), Xyza(15, -10, 5, 80), lim);
  expect_bounded_stop(Xyza(0.8, 0.2, -0.5, -2.0), Xyza(35, -30, 0, -150), lim);
  expect_bounded_stop(Xyza(0.05, -0.05, 0.01, 0.1), Xyza(-19, 19, -15, -90), lim);
  expect_bounded_stop(Xyza(0.01, 0.0, -0.002, 0.0), Xyza::Zero(), lim);
}

TEST(StopProfile, ReversingAxisReportsItsFullExcursion) {
  // v0 = 0.05 m/s with −19 m/s² already braking: ramping that to zero alone would take
  // 19²/(2·1000) = 0.18 m/s off the speed, so the axis overshoots backwards and returns.
  const StopProfile p(Xyza::Zero(), Xyza(0.05, 0, 0, 0), Xyza(-19, 0, 0, 0),
                      limits(20, 1000, 1, 1));
  EXPECT_LT(p.final_position()[0], 0.0);
  EXPECT_GT(p.excursion()[0], std::abs(p.final_position()[0]) - 1e-15);
}

TEST(StopProfile, InvalidInputStaysAtRestWhereItIs) {
  const Xyza x(0.1, 0.2, 0.3, 0.4);
  const StopProfile bad_limits(x, Xyza(1, 0, 0, 0), Xyza::Zero(), limits(0, 500, 1, 1));
  EXPECT_FALSE(bad_limits.valid());
  EXPECT_EQ(bad_limits.stopping_time_s(), 0.0);
  EXPECT_EQ(bad_limits.sample(0.1).position, x);
  const StopProfile nan_speed(x, Xyza(NAN, 0, 0, 0), Xyza::Zero(), limits(10, 500, 1, 1));
  EXPECT_FALSE(nan_speed.valid());
  EXPECT_EQ(nan_speed.sample(0.0).velocity, Xyza::Zero());
}

// --- ControlledStop set-up ----------------------------------------------------------------------

TEST(ControlledStop, RejectsABadConfiguration) {
  const auto delta = robots::make_robot("delta");
  StopConfig c;
  c.category = 0;  // category 0 is uncontrolled: not this class's job
  EXPECT_THROW(ControlledStop(delta, 1e-3, c), std::invalid_argument);
  c = {};
  c.max_angular_jerk = -1;
  EXPECT_THROW(ControlledStop(delta, 1e-3, c), std::invalid_argument);
  c = {};
  c.standstill_cycles = 0;
  EXPECT_THROW(ControlledStop(delta, 1e-3, c), std::invalid_argument);
  c = {};
  c.law = "pid";
  EXPECT_THROW(ControlledStop(delta, 1e-3, c), controllers::ParameterError);
  EXPECT_THROW(ControlledStop(delta, 0.0, StopConfig{}), std::invalid_argument);
  EXPECT_NO_THROW(ControlledStop(delta, 1e-3, StopConfig{}));
}

TEST(ControlledStop, ClampsEffortsToTheLimitsAndSaysSo) {
  // A Delta whose motors give only 0.5 N·m: braking 1 m/s at 20 m/s² while carrying the arms
  // against gravity needs more, so the stop must clamp, and report it.
  auto weak = robots::robot_description("delta");
  for (auto& chain : weak.chains) chain.effort_limit = 0.5;
  const robots::ParallelRobot model(weak);
  StopConfig c;
  c.max_deceleration = 20;
  ControlledStop stop(model, 1e-3, c);
  const PoseVector X = model.home_pose();
  robots::Kinematics k;
  ASSERT_EQ(model.try_kinematics_from_pose(X, PoseVector::Zero(3), k), robots::GeometryStatus::kOk);
  PoseVector X_dot(3);
  X_dot << 1.0, 0.0, 0.0;
  const JointVector q_dot = k.Jm * X_dot;
  ASSERT_EQ(stop.start(0.0, k.q, q_dot, X, X_dot, JointVector()), StopStatus::kOk);
  JointVector effort;
  ASSERT_EQ(stop.step(0.0, k.q, q_dot, effort), StopStatus::kOk);
  EXPECT_TRUE(stop.effort_clamped());
  EXPECT_EQ(stop.clamped_cycles(), 1);
  EXPECT_LE(effort.cwiseAbs().maxCoeff(), 0.5);
  EXPECT_EQ(effort.cwiseAbs().maxCoeff(), 0.5);
}

TEST(ControlledStop, StepBeforeStartOutputsNothing) {
  const auto delta = robots::make_robot("delta");
  ControlledStop stop(delta, 1e-3, StopConfig{});
  const JointVector q = delta.inverse_geometry(delta.home_pose());
  JointVector effort = JointVector::Constant(3, 7.0);
  EXPECT_EQ(stop.step(0.0, q, JointVector::Zero(3), effort), StopStatus::kNotStarted);
  EXPECT_EQ(effort, JointVector::Zero(3));
  EXPECT_EQ(stop.phase(), StopPhase::kIdle);
  EXPECT_EQ(stop.start(0.0, q, JointVector::Zero(2), delta.home_pose(), PoseVector::Zero(3), {}),
            StopStatus::kInvalidInput);
  EXPECT_EQ(stop.phase(), StopPhase::kIdle);
}

TEST(ControlledStop, FirstEffortIsTheAppliedOneExactly) {
  const auto delta = robots::make_robot("delta");
  ControlledStop stop(delta, 1e-3, StopConfig{});
  const JointVector q = delta.inverse_geometry(delta.home_pose());
  const JointVector rest = JointVector::Zero(3);
  JointVector applied(3);
  applied << 0.3, -0.2, 1.1;
  ASSERT_EQ(stop.start(0.0, q, rest, delta.home_pose(), PoseVector::Zero(3), applied),
            StopStatus::kOk);
  EXPECT_EQ(stop.phase(), StopPhase::kDecelerating);
  JointVector effort;
  ASSERT_EQ(stop.step(0.0, q, rest, effort), StopStatus::kOk);
  EXPECT_LT((effort - applied).norm(), 1e-12);  // bumpless: Controller::hand_over
  ASSERT_EQ(stop.step(1e-3, q, rest, effort), StopStatus::kOk);
  EXPECT_GT((effort - applied).norm(), 0.0);  // then the law's own effort takes over
  stop.reset();
  EXPECT_EQ(stop.phase(), StopPhase::kIdle);
  EXPECT_EQ(stop.step(2e-3, q, rest, effort), StopStatus::kNotStarted);
}

TEST(ControlledStop, HoldsTheLastReachablePoseWhenTheProfileLeavesTheWorkspace) {
  // 3 m/s at 1 m/s² would need 4.5 m: start() warns at once, and once the profile leaves the
  // Delta's reach the stop holds the last reachable reference at rest, latched.
  const auto delta = robots::make_robot("delta");
  StopConfig c;
  c.max_deceleration = 1.0;
  ControlledStop stop(delta, 1e-3, c);
  robots::Kinematics k;
  PoseVector X_dot(3);
  X_dot << 3.0, 0.0, 0.0;
  ASSERT_EQ(delta.try_kinematics_from_pose(delta.home_pose(), X_dot, k),
            robots::GeometryStatus::kOk);
  EXPECT_EQ(stop.start(0.0, k.q, k.q_dot, delta.home_pose(), X_dot, {}),
            StopStatus::kReferenceFault);
  EXPECT_EQ(stop.phase(), StopPhase::kDecelerating);
  JointVector effort, q = k.q;
  int first_fault = -1;
  PoseVector held;
  for (int i = 0; i < 2000 && first_fault < 0; ++i) {
    // The platform follows its reference exactly (open loop: the test moves the joints).
    const StopStatus s = stop.step(i * 1e-3, q, JointVector(stop.reference().q_dot), effort);
    if (s == StopStatus::kReferenceFault) {
      first_fault = i;
      held = stop.reference().X;
    } else {
      ASSERT_EQ(s, StopStatus::kOk);
    }
    q = stop.reference().q;
  }
  ASSERT_GT(first_fault, 0);
  EXPECT_EQ(stop.reference().q_dot, JointVector::Zero(3));
  EXPECT_EQ(stop.reference().X_ddot, PoseVector::Zero(3));
  EXPECT_EQ(stop.setpoint().velocity, Xyza::Zero());
  EXPECT_EQ(stop.step((first_fault + 1) * 1e-3, q, JointVector::Zero(3), effort),
            StopStatus::kReferenceFault);
  EXPECT_EQ(stop.reference().X, held);  // latched
  std::printf("[figure] unreachable stop profile: held after %.3f s at x %.1f mm\n",
              first_fault * 1e-3, 1e3 * (held[0] - delta.home_pose()[0]));
}

TEST(ControlledStop, IsOverdueWhenThePlatformNeverSettles) {
  const auto delta = robots::make_robot("delta");
  ControlledStop stop(delta, 1e-3, StopConfig{});  // standstill_timeout_s 0.5
  const JointVector q_home = delta.inverse_geometry(delta.home_pose());
  ASSERT_EQ(
      stop.start(0.0, q_home, JointVector::Zero(3), delta.home_pose(), PoseVector::Zero(3), {}),
      StopStatus::kOk);
  JointVector effort;
  double t = 0;
  for (int i = 0; i < 800; ++i, t = i * 1e-3) {  // 10 mrad, 5 Hz: millimetres at the platform
    const JointVector q = q_home + JointVector::Constant(3, 0.01 * std::sin(2 * M_PI * 5 * t));
    ASSERT_EQ(stop.step(t, q, JointVector::Zero(3), effort), StopStatus::kOk);
    EXPECT_EQ(stop.overdue(t), t > stop.predicted_stopping_time_s() + 0.5) << t;
  }
  EXPECT_EQ(stop.phase(), StopPhase::kDecelerating);
  EXPECT_FALSE(stop.standstill());
  EXPECT_TRUE(stop.overdue(t));
}

TEST(AllocationCounter, SeesAnAllocation) {  // the positive control of the zero counts below
  pkm::testing::AllocationScope scope;
  auto* p = new std::vector<double>(16);
  EXPECT_GT(scope.allocations(), 0u);
  delete p;
}

// --- closed loop against the simulated plant ----------------------------------------------------

PoseVector select_axes(const robots::ParallelRobot& robot, const Xyza& v) {
  PoseVector out(robot.num_dof());
  for (int a = 0; a < 4; ++a)
    if (const int j = robot.axis_index(static_cast<robots::Axis>(a)); j >= 0) out[j] = v[a];
  return out;
}

/// The plant side and the experiment's own law, wired as sim::ClosedLoop wires them, with the
/// supervisor's stop able to take over the drives at any cycle.
class Cell {
 public:
  explicit Cell(const scenarios::Scenario& scenario)
      : model_(scenario.robot()),
        dt_(1.0 / scenario.rate_hz()),
        trajectory_(scenario.make_trajectory()),
        plant_(scenario.make_plant(), scenario.sensors_and_drives(), scenario.payload_events(),
               model_.pose_from_offset(trajectory_->sample(0.0).position), dt_),
        normal_(scenario.make_law(0), dt_) {}

  const robots::ParallelRobot& model() const { return model_; }
  double dt() const { return dt_; }
  double time() const { return k_ * dt_; }
  const sim::PlantSide& plant() const { return plant_; }
  const trajectory::Trajectory& trajectory() const { return *trajectory_; }
  const JointVector& q() const { return q_; }
  const JointVector& q_dot() const { return q_dot_; }
  const JointVector& last_command() const { return command_; }

  /// measure(): the sensors at the current time (call once per cycle, first).
  void measure() { ASSERT_EQ(plant_.measure(time(), q_, q_dot_), robots::GeometryStatus::kOk); }
  /// One cycle of the normal law on `setpoint` (after measure()).
  void normal_cycle(const trajectory::CartesianSample& setpoint) {
    ASSERT_EQ(normal_.step(time(), q_, q_dot_, setpoint, {}, command_),
              robots::GeometryStatus::kOk);
    apply(command_);
  }
  /// Drives, then the plant over one cycle.
  void apply(const JointVector& command) {
    bool clipped = false;
    JointVector applied;
    plant_.actuate(command, applied, clipped);
    command_ = command;
    ASSERT_EQ(plant_.integrate(applied), robots::GeometryStatus::kOk);
    ++k_;
  }
  /// What the supervisor knows at the stop instant: the measured pose by FK warm-started on the
  /// setpoint, its rate Jm⁺q̇, and the setpoint's acceleration.
  void measured_platform(const trajectory::CartesianSample& setpoint, PoseVector& X,
                         PoseVector& X_dot, PoseVector& X_ddot) const {
    robots::Kinematics k;
    ASSERT_EQ(model_.try_kinematics_from_joints(q_, q_dot_, normal_.reference().X, k),
              robots::GeometryStatus::kOk);
    X = k.X;
    X_dot = k.X_dot;
    X_ddot = select_axes(model_, setpoint.acceleration);
  }
  /// The true platform pose and rate (the plant's state, not the measurement).
  Xyza true_offset() const { return to_xyza(plant_.state().X - model_.home_pose()); }
  Xyza true_rate() const { return to_xyza(plant_.state().X_dot); }

 private:
  Xyza to_xyza(const PoseVector& v) const {
    Xyza out = Xyza::Zero();
    for (int a = 0; a < 4; ++a)
      if (const int j = model_.axis_index(static_cast<robots::Axis>(a)); j >= 0) out[a] = v[j];
    return out;
  }
  robots::ParallelRobot model_;
  double dt_;
  std::unique_ptr<trajectory::Trajectory> trajectory_;
  sim::PlantSide plant_;
  sim::ControllerSide normal_;
  int k_ = 0;
  JointVector q_, q_dot_, command_;
};

struct StopCase {
  std::string robot;
  std::string scenario;  ///< path of the scenario file: plant, sensors, drives, normal law
  double stop_at_s;      ///< an instant of fast motion on its trajectory
  StopLimits limits;     ///< what the stop may ask of the axes (within the motors' means)
};
void PrintTo(const StopCase& c, std::ostream* os) {
  *os << c.robot;
}

// The standstill window: 50 ms at every robot's rate (1 kHz Delta, 10 kHz VELOCE and Dual-V,
// 5 kHz ARROW), i.e. a 0.5 mm box at the default 10 mm/s.
constexpr double kStandstillWindowS = 0.05;

StopConfig config_for(const StopCase& c, int category, double dt) {
  StopConfig config;
  config.category = category;
  config.max_deceleration = c.limits.max_deceleration;
  config.max_jerk = c.limits.max_jerk;
  config.max_angular_deceleration = c.limits.max_angular_deceleration;
  config.max_angular_jerk = c.limits.max_angular_jerk;
  config.standstill_cycles = static_cast<int>(std::lround(kStandstillWindowS / dt));
  return config;
}

/// Figures of one closed-loop stop, measured on the plant's true state.
struct StopRun {
  double speed0 = 0, angular_speed0 = 0;  ///< true |Ẋ| (m/s) and |α̇| at the stop instant
  double measured_speed0 = 0;             ///< the |Ẋ| the stop was given (filtered encoders)
  double predicted_time = 0, predicted_distance = 0, predicted_angle = 0;
  double time = -1;                // start → confirmed standstill (the stop's own figure)
  double distance = 0, angle = 0;  ///< true max |P − P0|, |α − α0| until standstill
  double overall_distance = 0, overall_angle = 0;  ///< the same over the whole run
  double speed_at_standstill = 0;          ///< true platform speed when standstill was declared
  double drift = 0, drift_angle = 0;       ///< true max |P − P(standstill)| over the hold
  double held_s = 0;                       ///< simulated time held after standstill
  double own_distance = 0, own_drift = 0;  ///< the stop's own figures (FK of measured joints)
  StopPhase final_phase = StopPhase::kIdle;
  bool standstill_at_end = false;
  double peak_effort_ratio = 0;  ///< max |Γ_i| / limit_i of the stop's efforts
  int clamped_cycles = 0;
  std::size_t allocations = 0;  ///< in start() and step()
  bool all_ok = true;           ///< every start()/step() returned kOk
};

/// Drives the scenario's plant with its normal law until `stop_at_s` (holding the trajectory's
/// first point instead when `from_rest`), then lets a stop of `category` take over, for `hold_s`
/// after standstill (category 2) or until kDone (category 1), at most predicted + 1 s.
StopRun run_stop(const StopCase& c, int category, double hold_s, bool from_rest = false) {
  StopRun r;
  const auto scenario = scenarios::Scenario::load(c.scenario);
  Cell cell(scenario);
  ControlledStop stop(cell.model(), cell.dt(), config_for(c, category, cell.dt()));
  const auto& traj = cell.trajectory();
  while (cell.time() < c.stop_at_s - 1e-9) {
    cell.measure();
    cell.normal_cycle(from_rest ? traj.sample(0.0) : traj.sample(cell.time()));
    if (::testing::Test::HasFatalFailure()) return r;
  }
  const JointVector limits = cell.model().effort_limits();
  cell.measure();
  const auto setpoint = from_rest ? traj.sample(0.0) : traj.sample(cell.time());
  PoseVector X, X_dot, X_ddot;
  cell.measured_platform(setpoint, X, X_dot, X_ddot);
  const Xyza P0 = cell.true_offset();
  r.speed0 = cell.true_rate().head<3>().norm();
  r.angular_speed0 = std::abs(cell.true_rate()[3]);
  r.measured_speed0 = select_axes(cell.model(), Xyza(1, 1, 1, 0)).cwiseProduct(X_dot).norm();
  JointVector effort;
  {
    pkm::testing::AllocationScope scope;
    const StopStatus started =
        stop.start(cell.time(), cell.q(), cell.q_dot(), X, X_dot, cell.last_command(), &X_ddot);
    r.allocations += scope.allocations();
    r.all_ok &= started == StopStatus::kOk;
  }
  r.predicted_time = stop.predicted_stopping_time_s();
  r.predicted_distance = stop.predicted_stopping_distance_m();
  r.predicted_angle = stop.predicted_stopping_angle_rad();
  const double t0 = cell.time();
  Xyza P_standstill = Xyza::Zero();
  double standstill_at = -1;
  while (cell.time() < t0 + r.predicted_time + 1.0 + hold_s) {
    if (cell.time() > t0) cell.measure();
    {
      pkm::testing::AllocationScope scope;
      const StopStatus s = stop.step(cell.time(), cell.q(), cell.q_dot(), effort);
      r.allocations += scope.allocations();
      r.all_ok &= s == StopStatus::kOk;
    }
    r.peak_effort_ratio =
        std::max(r.peak_effort_ratio, effort.cwiseAbs().cwiseQuotient(limits).maxCoeff());
    const Xyza P = cell.true_offset();
    r.overall_distance = std::max(r.overall_distance, (P - P0).head<3>().norm());
    r.overall_angle = std::max(r.overall_angle, std::abs(P[3] - P0[3]));
    if (standstill_at < 0) {
      r.distance = std::max(r.distance, (P - P0).head<3>().norm());
      r.angle = std::max(r.angle, std::abs(P[3] - P0[3]));
      if (stop.phase() != StopPhase::kDecelerating) {
        standstill_at = cell.time();
        P_standstill = P;
        r.speed_at_standstill = cell.true_rate().head<3>().norm();
        if (category == 1) {
          cell.apply(effort);
          break;  // the caller now removes power
        }
      }
    } else {
      r.drift = std::max(r.drift, (P - P_standstill).head<3>().norm());
      r.drift_angle = std::max(r.drift_angle, std::abs(P[3] - P_standstill[3]));
      r.held_s = cell.time() - standstill_at;
      if (r.held_s >= hold_s) break;
    }
    cell.apply(effort);
    if (::testing::Test::HasFatalFailure()) return r;
  }
  r.time = stop.actual_stopping_time_s();
  r.own_distance = stop.actual_stopping_distance_m();
  r.own_drift = stop.hold_drift_m();
  r.clamped_cycles = stop.clamped_cycles();
  r.final_phase = stop.phase();
  r.standstill_at_end = stop.standstill();
  return r;
}

// The bounds every stop must meet, on the plant's truth:
//  time      ≤ predicted + standstill window (N·dt: standstill is confirmed over it) + 50 ms
//            (the laws close their loops at 15–25 Hz, time constants ≤ 11 ms: 50 ms is several
//            of them for the platform to settle onto the profile's end);
//  distance  ≤ predicted + 2 mm (the experiments' laws track these trajectories to ~1 mm, so the
//            stop starts up to that far off its profile, and its own law may lag as much again);
//  angle     ≤ predicted + 0.5° on the same reasoning.
void expect_within_prediction(const StopCase& c, const StopRun& r, const char* what) {
  EXPECT_TRUE(r.all_ok) << what;
  EXPECT_EQ(r.allocations, 0u) << what << ": start()/step() allocated";
  ASSERT_GE(r.time, 0.0) << what << ": no standstill within predicted + 1 s";
  EXPECT_LE(r.time, r.predicted_time + kStandstillWindowS + 0.05) << what;
  EXPECT_LE(r.distance, r.predicted_distance + 2e-3) << what;
  EXPECT_LE(r.angle, r.predicted_angle + 0.5 * kDeg) << what;
  // The stop's own account (FK of the measured joints) agrees with the truth.
  EXPECT_NEAR(r.own_distance, r.distance, 0.5e-3) << what;
  // Braking within the configured limits is within the motors' means: nothing clamped.
  EXPECT_EQ(r.clamped_cycles, 0) << what;
  EXPECT_LE(r.peak_effort_ratio, 1.0) << what;
  // A stop worth testing: from a real speed, over a real distance.
  EXPECT_GT(r.speed0, 0.5) << c.robot;
  EXPECT_GT(r.predicted_distance, 0.02) << c.robot;
}

class StopsEveryRobot : public ::testing::TestWithParam<StopCase> {};

TEST_P(StopsEveryRobot, Category1ReachesStandstillWithinThePrediction) {
  const auto& c = GetParam();
  const StopRun r = run_stop(c, 1, 0.0);
  ASSERT_FALSE(HasFatalFailure());
  std::printf(
      "[figure] %s cat 1 from %.3f m/s, %.2f rad/s: time predicted %.1f ms, measured %.1f ms; "
      "distance predicted %.2f mm, measured %.2f mm; angle predicted %.2f°, measured %.2f°; "
      "peak |Γ|/limit %.2f\n",
      c.robot.c_str(), r.speed0, r.angular_speed0, 1e3 * r.predicted_time, 1e3 * r.time,
      1e3 * r.predicted_distance, 1e3 * r.distance, r.predicted_angle / kDeg, r.angle / kDeg,
      r.peak_effort_ratio);
  expect_within_prediction(c, r, "category 1");
  EXPECT_EQ(r.final_phase, StopPhase::kDone);
  // Standstill is real when declared: the true platform has all but stopped (the Delta's
  // closed loop jitters by microns at a few mm/s on its encoder counts).
  EXPECT_LT(r.speed_at_standstill, 0.02);
}

// Category 2 holds the reached pose with power on. Drift bound 0.5 mm / 0.5°: the hold error of
// a law without integral action is the static one (gravity-model and friction error over the
// stiffness), already there at standstill, so what may change afterwards is the settling of the
// last profile error and the encoder-count jitter (Delta: a count is ~0.3 mrad, tens of µm at the
// platform); 0.5 mm is an order of magnitude above both and still well inside a typical safe
// operating stop window.
TEST_P(StopsEveryRobot, Category2HoldsThePoseAfterStandstill) {
  const auto& c = GetParam();
  const StopRun r = run_stop(c, 2, 2.0);
  ASSERT_FALSE(HasFatalFailure());
  std::printf(
      "[figure] %s cat 2: time predicted %.1f ms, measured %.1f ms; distance predicted %.2f mm, "
      "measured %.2f mm; hold %.1f s: drift %.3f mm (own %.3f mm), %.3f°; peak |Γ|/limit %.2f\n",
      c.robot.c_str(), 1e3 * r.predicted_time, 1e3 * r.time, 1e3 * r.predicted_distance,
      1e3 * r.distance, r.held_s, 1e3 * r.drift, 1e3 * r.own_drift, r.drift_angle / kDeg,
      r.peak_effort_ratio);
  expect_within_prediction(c, r, "category 2");
  EXPECT_EQ(r.final_phase, StopPhase::kHolding);
  EXPECT_GE(r.held_s, 2.0 - 1e-9);
  EXPECT_LT(r.drift, 0.5e-3);
  EXPECT_LT(r.drift_angle, 0.5 * kDeg);
  EXPECT_TRUE(r.standstill_at_end);
}

// A stop commanded while the robot already stands (its normal law holding the first point of
// the trajectory) must leave it there: standstill as soon as the window is full (+ 50 ms, as
// above), and the platform within 0.5 mm / 0.5° of where it stood for 1 s. Not less: two real
// effects move it by tenths of a millimetre. (1) The measured rate the profile starts from is
// the encoders' filtered difference, at rest a flicker of tens of mm/s (Dual-V: ~37 mm/s while
// the platform moves at 1.5): the stop brakes that phantom speed and the platform follows a
// little. (2) The experiments' laws integrate (RISE, DCAL, L1) and so carry the unknown payload
// and plate-mass error; the stop's computed torque uses the nominal model, so once the
// hand-over offset has decayed it holds where its own model error puts it (Delta: ~0.35 mm of
// sag, the same with ideal sensors).
TEST_P(StopsEveryRobot, StartedAtRestStaysAtRest) {
  const auto& c = GetParam();
  StopCase at_rest = c;
  at_rest.stop_at_s = 0.5;  // the normal law has settled on the first point by then
  const StopRun r = run_stop(at_rest, 2, 1.0, /*from_rest=*/true);
  ASSERT_FALSE(HasFatalFailure());
  std::printf(
      "[figure] %s at rest: true speed %.2f mm/s, measured %.2f mm/s; predicted %.2f ms, "
      "%.3f mm; standstill after %.1f ms; moved at most %.3f mm, %.3f°\n",
      c.robot.c_str(), 1e3 * r.speed0, 1e3 * r.measured_speed0, 1e3 * r.predicted_time,
      1e3 * r.predicted_distance, 1e3 * r.time, 1e3 * r.overall_distance, r.overall_angle / kDeg);
  EXPECT_TRUE(r.all_ok);
  EXPECT_EQ(r.allocations, 0u);
  ASSERT_GE(r.time, 0.0);
  EXPECT_LE(r.time, r.predicted_time + kStandstillWindowS + 0.05);
  EXPECT_LT(r.overall_distance, 0.5e-3);
  EXPECT_LT(r.overall_angle, 0.5 * kDeg);
  EXPECT_EQ(r.clamped_cycles, 0);
  EXPECT_TRUE(r.standstill_at_end);
}

std::vector<StopCase> stop_cases() {
  const std::string data = PKM_TEST_DATA_DIR, files = PKM_SCENARIO_DIR;
  return {
      {"delta", data + "/small_delta.pbtxt", 0.175, limits(20, 1000, 1, 1)},
      {"veloce", files + "/exp7_veloce_pd_vs_l1.pbtxt", 0.1, limits(40, 2000, 100, 5000)},
      {"dual_v", data + "/small_dual_v.pbtxt", 0.125, limits(10, 500, 20, 1000)},
      {"arrow", files + "/exp9_arrow_l1_vs_l1_adaptive_ff.pbtxt", 1.0, limits(5, 250, 30, 1000)},
  };
}

INSTANTIATE_TEST_SUITE_P(AllRobots, StopsEveryRobot, ::testing::ValuesIn(stop_cases()),
                         [](const auto& info_) { return info_.param.robot; });

// The drives' view of a controlled stop over a lost burst of commands (a link or a busy host),
// from halfway through its deceleration for 100 ms: with pure torque they hold the last braking
// torque, with torque + PD (ControlledStop::drive_law) they run the stop's own feedback along its
// profile, known to its end. Returns the largest true distance from the profile from the burst
// on (the profile holds at its end: standstill, category 2).
double profile_error_over_a_lost_burst(const StopCase& c, bool torque_pd, double burst_s = 0.1) {
  const auto scenario = scenarios::Scenario::load(c.scenario);
  Cell cell(scenario);
  ControlledStop stop(cell.model(), cell.dt(), config_for(c, 2, cell.dt()));
  const auto& traj = cell.trajectory();
  while (cell.time() < c.stop_at_s - 1e-9) {
    cell.measure();
    cell.normal_cycle(traj.sample(cell.time()));
  }
  cell.measure();
  PoseVector X, X_dot, X_ddot;
  cell.measured_platform(traj.sample(cell.time()), X, X_dot, X_ddot);
  EXPECT_EQ(stop.start(cell.time(), cell.q(), cell.q_dot(), X, X_dot, cell.last_command(), &X_ddot),
            StopStatus::kOk);
  const double t0 = cell.time(), lose_from = t0 + 0.5 * stop.predicted_stopping_time_s();
  const JointVector limits = cell.model().effort_limits();
  sim::TorquePdCommand held;
  StopDriveLaw law;
  JointVector effort, out;
  long long age = 0;
  double worst = 0;
  while (cell.time() < t0 + stop.predicted_stopping_time_s() + 0.3) {
    if (cell.time() > t0) cell.measure();
    EXPECT_EQ(stop.step(cell.time(), cell.q(), cell.q_dot(), effort), StopStatus::kOk);
    if (cell.time() >= lose_from && cell.time() < lose_from + burst_s - 1e-9) {
      ++age;  // lost: the drives run the last command at its age
    } else {
      held = sim::TorquePdCommand::torque(effort);
      if (torque_pd) {
        EXPECT_TRUE(stop.drive_law(0.08, law));
        held.q_at = cell.q();
        held.q_dot_at = cell.q_dot();
        held.kp = law.kp;
        held.kd = law.kd;
        held.qd_dot = law.qd_dot;
        held.qd_ddot = law.qd_ddot;
        held.horizon_s = law.horizon_s;
        held.qd_delta_h = law.qd_delta_h;
        held.qd_dot_h = law.qd_dot_h;
        held.qd_ddot_h = law.qd_ddot_h;
        held.tau_min = -limits;
        held.tau_max = limits;
      }
      age = 0;
    }
    (void)sim::drive_effort(held, cell.q(), cell.q_dot(), static_cast<double>(age) * cell.dt(),
                            out);
    if (cell.time() >= lose_from) {
      Xyza profile = Xyza::Zero();
      for (int a = 0; a < 4; ++a) profile[a] = stop.setpoint().position[a];
      worst = std::max(worst, (cell.true_offset() - profile).head<3>().norm());
    }
    cell.apply(out);
    if (::testing::Test::HasFatalFailure()) return worst;
  }
  return worst;
}

// Measured (Delta, 1 kHz, 100 cycles lost from halfway through the braking): pure torque leaves
// the profile by 69 mm (the braking torque held past standstill drives the platform back);
// torque + PD by 2.3 mm (0.7 mm lossless: the stop's own tracking).
TEST(ControlledStop, OverALostBurstTheDrivesRunTheStopsOwnFeedbackAlongItsProfile) {
  const StopCase c = stop_cases()[0];
  ASSERT_EQ(c.robot, "delta");
  const double pure = profile_error_over_a_lost_burst(c, false);
  const double pd = profile_error_over_a_lost_burst(c, true);
  const double lossless = profile_error_over_a_lost_burst(c, true, 0.0);
  std::printf(
      "[figure] delta cat 2, 100 commands lost mid-stop: largest distance from the "
      "profile %.2f mm with pure torque, %.2f mm with torque + PD (%.2f mm lossless)\n",
      1e3 * pure, 1e3 * pd, 1e3 * lossless);
  EXPECT_LT(pd, 0.1 * pure);
  EXPECT_LT(pd, lossless + 2e-3);
}

}  // namespace
}  // namespace pkm::supervisor
