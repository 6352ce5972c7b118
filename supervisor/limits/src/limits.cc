// The safety supervisor's limit checks (limits.h). The header gives the order of the effort
// stages and the reasons for it; the comments here say why each step is written as it is.
#include "pkm/supervisor/limits.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iterator>
#include <stdexcept>
#include <string>
#include <utility>

namespace pkm::supervisor {
namespace {

using robots::GeometryStatus;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Every bound is tested through this: a NaN value counts as a violation, so that no comparison
/// can let a NaN through (a plain `value > limit` is false for NaN).
bool violates(double value, double limit) noexcept {
  return !(value <= limit);
}

/// Saturating the internal force aims this fraction below the bound, so that the rounding of the
/// later checks (‖(I − R)Γ‖ recomputed on the saturated Γ) does not trip on the bound itself.
constexpr double kInternalForceMargin = 1e-9;

/// nextafter steps allowed to bring the edge of a rate window within the step as the final
/// verification computes it: fl(last + step) − last can exceed step by an ulp.
constexpr int kRoundingSteps = 4;

/// The largest h ≤ hi with fl(h − last) ≤ step; `last` itself if rounding will not give one.
double tighten_upper(double hi, double last, double step) noexcept {
  for (int k = 0; k < kRoundingSteps && hi - last > step; ++k)
    hi = std::nextafter(hi, -std::numeric_limits<double>::infinity());
  return hi - last > step ? last : hi;
}
/// The smallest l ≥ lo with fl(last − l) ≤ step.
double tighten_lower(double lo, double last, double step) noexcept {
  for (int k = 0; k < kRoundingSteps && last - lo > step; ++k)
    lo = std::nextafter(lo, std::numeric_limits<double>::infinity());
  return last - lo > step ? last : lo;
}

// --- set-up validation (throws) --------------------------------------------------------------

std::string number(double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, end) : std::string("?");
}

std::string indexed(std::string_view field, int i) {
  return std::string(field) + "[" + std::to_string(i) + "]";
}

[[noreturn]] void fail(const std::string& field, double value, const std::string& expected) {
  throw std::invalid_argument(field + " = " + number(value) + ": expected " + expected);
}

void require_size(const JointVector& v, std::string_view field,
                  const robots::ParallelRobot& robot) {
  if (v.size() != robot.num_actuators())
    throw std::invalid_argument(std::string(field) + " has " + std::to_string(v.size()) +
                                " entries: expected " + std::to_string(robot.num_actuators()) +
                                " (one per actuator of " + robot.name() + ")");
}

/// A bound > 0; +inf (no limit) only where `may_be_off`.
void require_positive(const std::string& field, double value, bool may_be_off) {
  if (may_be_off) {
    if (!(value > 0.0)) fail(field, value, "> 0 (+inf for no limit)");
  } else if (!(std::isfinite(value) && value > 0.0)) {
    fail(field, value, "a finite value > 0");
  }
}

void require_finite(const std::string& field, double value) {
  if (!std::isfinite(value)) fail(field, value, "a finite value");
}

/// min ≤ max, each a number (±inf for no limit).
void require_ordered(const std::string& min_field, double min, const std::string& max_field,
                     double max) {
  if (std::isnan(min)) fail(min_field, min, "a number (-inf for no limit)");
  if (std::isnan(max)) fail(max_field, max, "a number (+inf for no limit)");
  if (min > max) fail(min_field, min, "<= " + max_field + " = " + number(max));
}

void validate_workspace(const Workspace& w) {
  switch (w.shape) {
    case Workspace::Shape::kNone:
      return;
    case Workspace::Shape::kBox:
      for (int a = 0; a < 3; ++a)
        require_ordered(indexed("limits.workspace.box_min", a), w.box_min[a],
                        indexed("limits.workspace.box_max", a), w.box_max[a]);
      return;
    case Workspace::Shape::kCylinder:
      require_positive("limits.workspace.cylinder_radius", w.cylinder_radius, true);
      for (int a = 0; a < 2; ++a)
        require_finite(indexed("limits.workspace.cylinder_center_xy", a), w.cylinder_center_xy[a]);
      require_ordered("limits.workspace.z_min", w.z_min, "limits.workspace.z_max", w.z_max);
      return;
  }
  fail("limits.workspace.shape", static_cast<double>(w.shape), "kNone, kBox or kCylinder");
}

}  // namespace

// --- names -----------------------------------------------------------------------------------

// In Check's order: one entry per check, the only place its name and reaction are written.
// Defaults: non-finite, wrong size or robot, no kinematics → category 0 (nothing sensible to
// brake with); stale, out-of-order and future seqs → no stop (the sample is rejected and
// recorded, the last command stays); everything else → category 1.
constexpr CheckInfo kChecks[] = {
    {"none", false, false, -1},
    {"wrong_size", true, true, 0},
    {"non_finite", true, true, 0},
    {"stale_seq", true, false, -1},
    {"out_of_order_seq", true, false, -1},
    {"effort_limit", true, false, 1},
    {"effort_rate", true, false, 1},
    {"joint_position", true, false, 1},
    {"joint_velocity", true, false, 1},
    {"workspace", true, true, 1},
    {"internal_force", true, false, 1},
    {"internal_force_component", true, false, 1},
    {"geometry", true, true, 0},
    {"no_state", false, false, 0},
    {"wrong_robot", true, true, 0},
    {"future_seq", true, false, -1},
    {"sustained_saturation", true, true, 1},
#ifdef PKM_TEST_ONLY_CHECK
    {"test_only", true, false, 1},
#endif
};
static_assert(std::size(kChecks) == kCheckCount, "every Check has its entry, in order");

const CheckInfo& check_info(Check check) noexcept {
  static constexpr CheckInfo kUnknown{"unknown", false, true, 0};
  const auto i = static_cast<std::size_t>(check);
  return i < std::size(kChecks) ? kChecks[i] : kUnknown;
}

std::string_view to_string(Check check) noexcept {
  return check_info(check).name;
}

std::string_view to_string(Input input) noexcept {
  switch (input) {
    case Input::kNone:
      return "none";
    case Input::kSeq:
      return "seq";
    case Input::kJointPosition:
      return "q";
    case Input::kJointVelocity:
      return "q_dot";
    case Input::kPose:
      return "X";
    case Input::kEffort:
      return "effort";
    case Input::kOutput:
      return "output";
  }
  return "unknown";
}

// --- CheckResult -----------------------------------------------------------------------------

void CheckResult::add(const Verdict& v) noexcept {
  tripped |= v.tripped;  // an overflowed trip still trips
  if (count < kMaxVerdicts) {
    if (v.tripped && first_trip < 0) first_trip = count;
    verdicts[count++] = v;
    return;
  }
  ++overflow;
  if (!v.tripped) return;
  // The reason for a trip matters more than a saturation note: drop the latest non-tripping
  // verdict, keeping the order of the others.
  int drop = count - 1;
  while (drop >= 0 && verdicts[drop].tripped) --drop;
  if (drop < 0) return;  // full of trips already: keep the first ones
  for (int k = drop; k + 1 < count; ++k) verdicts[k] = verdicts[k + 1];
  verdicts[count - 1] = v;
  first_trip = 0;
  while (!verdicts[first_trip].tripped) ++first_trip;
}

void CheckResult::clear() noexcept {
  count = 0;
  overflow = 0;
  tripped = false;
  rejected = false;
  modified = false;
  first_trip = -1;
  geometry = GeometryStatus::kOk;
  internal_force_in = 0.0;
  internal_force_out = 0.0;
}

const Verdict* CheckResult::find(Check check) const noexcept {
  for (const Verdict& v : *this)
    if (v.check == check) return &v;
  return nullptr;
}

// --- defaults --------------------------------------------------------------------------------

Limits default_limits(const robots::ParallelRobot& robot) {
  const int n = robot.num_actuators();
  const auto& d = robot.description();
  Limits l;
  l.effort_max = robot.effort_limits();
  l.effort_action = Action::kSaturate;
  l.effort_rate_max = JointVector::Constant(n, kNoLimit);
  l.q_min.resize(n);
  l.q_max.resize(n);
  for (int i = 0; i < n; ++i) {
    l.q_min[i] = d.chains[i].joint_min;
    l.q_max[i] = d.chains[i].joint_max;
  }
  l.q_dot_max = JointVector::Constant(n, kNoLimit);
  // The verified box (robot_description.h: workspace_min/max are offsets from home).
  const Eigen::Vector3d a = robot.platform_position(robot.pose_from_offset(d.workspace_min));
  const Eigen::Vector3d b = robot.platform_position(robot.pose_from_offset(d.workspace_max));
  l.workspace.shape = Workspace::Shape::kBox;
  l.workspace.box_min = a.cwiseMin(b);
  l.workspace.box_max = a.cwiseMax(b);
  l.project_internal_forces = false;
  l.internal_force_norm_max = kNoLimit;
  l.internal_force_component_max = kNoLimit;
  l.internal_force_action = Action::kTrip;
  return l;
}

// --- LimitChecker ----------------------------------------------------------------------------

LimitChecker::LimitChecker(const robots::ParallelRobot& robot, Limits limits, double dt)
    : robot_(&robot),
      limits_(std::move(limits)),
      dt_(dt),
      n_(robot.num_actuators()),
      redundant_(robot.is_redundant()) {
  if (!(std::isfinite(dt) && dt > 0.0)) fail("dt", dt, "a finite control period > 0 (s)");
  const Limits& l = limits_;
  require_size(l.effort_max, "limits.effort_max", robot);
  require_size(l.effort_rate_max, "limits.effort_rate_max", robot);
  require_size(l.q_min, "limits.q_min", robot);
  require_size(l.q_max, "limits.q_max", robot);
  require_size(l.q_dot_max, "limits.q_dot_max", robot);
  for (int i = 0; i < n_; ++i) {
    require_positive(indexed("limits.effort_max", i), l.effort_max[i], false);
    require_positive(indexed("limits.effort_rate_max", i), l.effort_rate_max[i], true);
    require_ordered(indexed("limits.q_min", i), l.q_min[i], indexed("limits.q_max", i), l.q_max[i]);
    require_positive(indexed("limits.q_dot_max", i), l.q_dot_max[i], true);
  }
  validate_workspace(l.workspace);
  require_positive("limits.internal_force_norm_max", l.internal_force_norm_max, true);
  require_positive("limits.internal_force_component_max", l.internal_force_component_max, true);

  effort_step_max_ = l.effort_rate_max * dt_;
  rate_limited_ = effort_step_max_.array().isFinite().any();
  // R = I on a non-redundant robot [4.47]: (I − R)Γ = 0, nothing to bound.
  internal_force_bounded_ = redundant_ && (std::isfinite(l.internal_force_norm_max) ||
                                           std::isfinite(l.internal_force_component_max));
  zero_rate_ = PoseVector::Zero(robot.num_dof());
  projector_ = answered_projector_ = JointMatrix::Identity(n_, n_);
  internal_projector_ = answered_internal_projector_ = JointMatrix::Zero(n_, n_);
  last_output_ = JointVector::Zero(n_);
  effort_ = JointVector::Zero(n_);
  internal_ = JointVector::Zero(n_);
}

void LimitChecker::reset() noexcept {
  has_state_ = false;
  state_seq_ = 0;
  has_kinematics_ = false;
  has_effort_seq_ = false;
  effort_seq_ = 0;
  has_last_output_ = false;
  last_output_.setZero(n_);
  at_answered_pose_ = false;
}

bool LimitChecker::set_last_output(const JointVector& applied) noexcept {
  if (applied.size() != n_ || !applied.allFinite()) return false;
  last_output_ = applied;
  has_last_output_ = true;
  return true;
}

template <typename Vector>
bool LimitChecker::check_input(const Vector& v, int expected_size, Input input,
                               CheckResult& r) noexcept {
  if (v.size() != expected_size) {
    r.add({Check::kWrongSize, -1, static_cast<double>(v.size()), static_cast<double>(expected_size),
           true, input});
    return false;
  }
  for (int i = 0; i < expected_size; ++i)
    if (!std::isfinite(v[i])) {  // one verdict per vector: its first bad entry says enough
      r.add({Check::kNonFinite, i, v[i], kNaN, true, input});
      return false;
    }
  return true;
}

const CheckResult& LimitChecker::check_state(std::uint64_t seq, const JointVector& q,
                                             const JointVector& q_dot,
                                             const PoseVector& X) noexcept {
  CheckResult& r = state_result_;
  r.clear();
  // An older state than one already checked: drop it unread, keep that one's kinematics.
  if (has_state_ && seq < state_seq_) {
    r.add({Check::kOutOfOrderSeq, -1, static_cast<double>(seq), static_cast<double>(state_seq_),
           true, Input::kSeq});
    r.rejected = true;
    return r;
  }
  has_state_ = true;
  state_seq_ = seq;
  has_kinematics_ = false;
  const Limits& l = limits_;

  // Below, q, q̇ and X are finite and the bounds are numbers (constructor): plain comparisons.
  if (check_input(q, n_, Input::kJointPosition, r))
    for (int i = 0; i < n_; ++i) {
      if (q[i] < l.q_min[i])
        r.add({Check::kJointPosition, i, q[i], l.q_min[i], true, Input::kJointPosition});
      else if (q[i] > l.q_max[i])
        r.add({Check::kJointPosition, i, q[i], l.q_max[i], true, Input::kJointPosition});
    }
  if (check_input(q_dot, n_, Input::kJointVelocity, r))
    for (int i = 0; i < n_; ++i)
      if (std::abs(q_dot[i]) > l.q_dot_max[i])
        r.add({Check::kJointVelocity, i, q_dot[i], l.q_dot_max[i], true, Input::kJointVelocity});

  if (check_input(X, robot_->num_dof(), Input::kPose, r)) {
    check_workspace(X, r);
    // Jm, Jm⁺ once per cycle.
    r.geometry = kinematics_at(X, kinematics_, projector_, internal_projector_);
    if (r.geometry == GeometryStatus::kOk)
      has_kinematics_ = true;
    else
      r.add({Check::kGeometry, -1, kNaN, kNaN, true, Input::kPose});
  }
  return r;
}

GeometryStatus LimitChecker::kinematics_at(const PoseVector& X, robots::Kinematics& k,
                                           JointMatrix& R, JointMatrix& A) const noexcept {
  // The rate does not matter for R, hence Ẋ = 0.
  GeometryStatus status = robot_->try_kinematics_from_pose(X, zero_rate_, k, nullptr, true);
  if (status == GeometryStatus::kOk && redundant_) {
    robot_->internal_force_projector(k, R);  // R = (Jm⁺)ᵀJmᵀ [4.47]
    A = JointMatrix::Identity(n_, n_) - R;
    // Jm⁺ passed the rank test, so R is finite; checked anyway: every bound relies on it.
    if (!A.allFinite()) status = GeometryStatus::kSingular;
  }
  return status;
}

void LimitChecker::check_workspace(const PoseVector& X, CheckResult& r) const noexcept {
  const Workspace& w = limits_.workspace;
  if (w.shape == Workspace::Shape::kNone) return;
  const Eigen::Vector3d P = robot_->platform_position(X);
  auto axis = [&](int a, double min, double max) {
    if (P[a] < min)
      r.add({Check::kWorkspace, a, P[a], min, true, Input::kPose});
    else if (P[a] > max)
      r.add({Check::kWorkspace, a, P[a], max, true, Input::kPose});
  };
  if (w.shape == Workspace::Shape::kBox) {
    for (int a = 0; a < 3; ++a) axis(a, w.box_min[a], w.box_max[a]);
    return;
  }
  const double radius =
      std::hypot(P.x() - w.cylinder_center_xy.x(), P.y() - w.cylinder_center_xy.y());
  if (violates(radius, w.cylinder_radius))
    r.add({Check::kWorkspace, -1, radius, w.cylinder_radius, true, Input::kPose});
  axis(2, w.z_min, w.z_max);
}

double LimitChecker::check_internal_force(JointVector& effort, bool may_saturate,
                                          CheckResult& r) noexcept {
  const Limits& l = limits_;
  internal_.noalias() = effort_internal_force_projector() * effort;  // Γint = (I − R)Γ [4.47]
  const double norm = internal_.norm();
  const bool saturate = may_saturate && l.internal_force_action == Action::kSaturate;
  double scale = 1.0;
  if (violates(norm, l.internal_force_norm_max)) {
    r.add({Check::kInternalForce, -1, norm, l.internal_force_norm_max, !saturate, Input::kEffort});
    scale = std::min(scale, l.internal_force_norm_max / norm);
  }
  for (int i = 0; i < n_; ++i)
    if (violates(std::abs(internal_[i]), l.internal_force_component_max)) {
      r.add({Check::kInternalForceComponent, i, internal_[i], l.internal_force_component_max,
             !saturate, Input::kEffort});
      scale = std::min(scale, l.internal_force_component_max / std::abs(internal_[i]));
    }
  // Γ ← RΓ + s(I − R)Γ: only the internal part shrinks, the platform wrench JmᵀΓ is unchanged
  // (Jmᵀ(I − R) = 0). A NaN scale (NaN norm) leaves Γ as is; the final verification trips it.
  if (saturate && scale < 1.0) effort -= (1.0 - scale * (1.0 - kInternalForceMargin)) * internal_;
  return norm;
}

bool LimitChecker::saturate_effort(JointVector& effort, CheckResult& r) noexcept {
  const Limits& l = limits_;
  const bool trip_on_effort = l.effort_action == Action::kTrip;
  bool changed = false;
  for (int i = 0; i < n_; ++i)
    if (violates(std::abs(effort[i]), l.effort_max[i])) {
      r.add({Check::kEffortLimit, i, effort[i], l.effort_max[i], trip_on_effort, Input::kEffort});
      if (!trip_on_effort) {
        effort[i] = std::clamp(effort[i], -l.effort_max[i], l.effort_max[i]);
        changed = true;
      }
    }
  return changed;
}

bool LimitChecker::saturate_rate(JointVector& effort, CheckResult& r) noexcept {
  const Limits& l = limits_;
  const bool trip_on_rate = l.effort_rate_action == Action::kTrip;
  bool changed = false;
  for (int i = 0; i < n_; ++i) {
    const double step = effort_step_max_[i];
    const double last = last_output_[i];
    const double change = effort[i] - last;
    if (!violates(std::abs(change), step)) continue;  // also skips a rate limit that is off
    // The window the output may take: within a step of the last output and within the effort
    // limit. It is empty when the last output (set_last_output) lies beyond the effort limit by
    // more than a step: neither bound can then be kept by saturating.
    const double effort_max = l.effort_max[i];
    const double hi = tighten_upper(std::min(last + step, effort_max), last, step);
    const double lo = tighten_lower(std::max(last - step, -effort_max), last, step);
    const bool feasible = lo <= hi;
    r.add({Check::kEffortRate, i, change / dt_, l.effort_rate_max[i], trip_on_rate || !feasible,
           Input::kEffort});
    if (!trip_on_rate && feasible) {
      effort[i] = std::clamp(effort[i], lo, hi);
      changed = true;
    }
  }
  return changed;
}

double LimitChecker::verify_output(const JointVector& effort, CheckResult& r) noexcept {
  const Limits& l = limits_;
  auto fail_output = [&r](Check check, int i, double value, double limit) {
    r.add({check, i, value, limit, true, Input::kOutput});
  };
  for (int i = 0; i < n_; ++i) {
    if (!std::isfinite(effort[i])) {
      fail_output(Check::kNonFinite, i, effort[i], kNaN);
      continue;
    }
    if (violates(std::abs(effort[i]), l.effort_max[i]))
      fail_output(Check::kEffortLimit, i, effort[i], l.effort_max[i]);
    if (has_last_output_ && violates(std::abs(effort[i] - last_output_[i]), effort_step_max_[i]))
      fail_output(Check::kEffortRate, i, (effort[i] - last_output_[i]) / dt_, l.effort_rate_max[i]);
  }
  if (!redundant_) return 0.0;
  internal_.noalias() = effort_internal_force_projector() * effort;
  const double norm = internal_.norm();
  if (internal_force_bounded_) {
    if (violates(norm, l.internal_force_norm_max))
      fail_output(Check::kInternalForce, -1, norm, l.internal_force_norm_max);
    for (int i = 0; i < n_; ++i)
      if (violates(std::abs(internal_[i]), l.internal_force_component_max))
        fail_output(Check::kInternalForceComponent, i, internal_[i],
                    l.internal_force_component_max);
  }
  return norm;
}

const CheckResult& LimitChecker::trip(CheckResult& r, JointVector& out) noexcept {
  out.setZero(n_);
  // What `out` says to apply is what the next rate limit starts from.
  last_output_.setZero(n_);
  has_last_output_ = true;
  return r;
}

const CheckResult& LimitChecker::check_effort(std::uint64_t effort_seq, const JointVector& tau,
                                              JointVector& out,
                                              std::uint64_t late_cycles) noexcept {
  at_answered_pose_ = false;
  return judge_effort(effort_seq, tau, out, late_cycles);
}

const CheckResult& LimitChecker::check_effort_at(const PoseVector& X_at, std::uint64_t effort_seq,
                                                 const JointVector& tau, JointVector& out,
                                                 std::uint64_t late_cycles) noexcept {
  // A = I − R where the command answers [4.47]: R moves with the pose, and a late effort's state
  // is not the last checked one. The last state's kinematics stay for the next check_effort.
  at_answered_pose_ = true;
  has_answered_kinematics_ = X_at.size() == robot_->num_dof() && X_at.allFinite() &&
                             kinematics_at(X_at, answered_kinematics_, answered_projector_,
                                           answered_internal_projector_) == GeometryStatus::kOk;
  return judge_effort(effort_seq, tau, out, late_cycles);
}

const CheckResult& LimitChecker::judge_effort(std::uint64_t effort_seq, const JointVector& tau,
                                              JointVector& out,
                                              std::uint64_t late_cycles) noexcept {
  CheckResult& r = effort_result_;
  r.clear();
  r.internal_force_in = r.internal_force_out = kNaN;

  // 1. seq: a stale or out-of-order sample is dropped unread and changes nothing.
  if (has_state_ && effort_seq < state_seq_ && state_seq_ - effort_seq > late_cycles)
    r.add({Check::kStaleSeq, -1, static_cast<double>(effort_seq),
           static_cast<double>(state_seq_ - late_cycles), true, Input::kSeq});
  if (has_effort_seq_ && effort_seq < effort_seq_)
    r.add({Check::kOutOfOrderSeq, -1, static_cast<double>(effort_seq),
           static_cast<double>(effort_seq_), true, Input::kSeq});
  if (r.tripped) {
    r.rejected = true;
    out.setZero(n_);
    return r;
  }

  // 2. validity. The seq was acceptable, so it advances whatever the content.
  if (!has_kinematics_)
    r.add({Check::kNoState, -1, kNaN, kNaN, true, Input::kNone});
  else if (at_answered_pose_ && !has_answered_kinematics_)  // no R where the command applies
    r.add({Check::kGeometry, -1, kNaN, kNaN, true, Input::kPose});
  check_input(tau, n_, Input::kEffort, r);
  effort_seq_ = effort_seq;
  has_effort_seq_ = true;
  if (r.tripped) return trip(r, out);
  effort_ = tau;  // from here on only effort_ is read: `out` may be `tau`
#ifdef PKM_TEST_ONLY_CHECK
  // The test build's check: an effort of exactly 12345 on actuator 0 trips.
  if (effort_[0] == 12345.0)
    r.add({Check::kTestOnly, 0, effort_[0], 12345.0, true, Input::kEffort});
  if (r.tripped) return trip(r, out);
#endif

  // 3.–4. projection [4.48] and internal-force bounds.
  r.internal_force_in = 0.0;
  if (redundant_) {
    internal_.noalias() = effort_internal_force_projector() * effort_;
    r.internal_force_in = internal_.norm();
    if (limits_.project_internal_forces) effort_ -= internal_;  // Γ* = RΓ = Γ − (I − R)Γ
    if (internal_force_bounded_) check_internal_force(effort_, true, r);
    if (r.tripped) return trip(r, out);
    for (int i = 0; i < n_; ++i)  // (I − R)Γ overflows for |Γ| near DBL_MAX
      if (!std::isfinite(effort_[i])) {
        r.add({Check::kNonFinite, i, effort_[i], kNaN, true, Input::kEffort});
        return trip(r, out);
      }
  }

  // 5. effort limit, per actuator as the drives clamp.
  bool saturated = saturate_effort(effort_, r);
  if (r.tripped) return trip(r, out);

  // 6. rate limit from the last output.
  if (has_last_output_ && rate_limited_) {
    saturated |= saturate_rate(effort_, r);
    if (r.tripped) return trip(r, out);
  }

  // 7. per-actuator clamping moved Γ off the range of Jm: its internal force, checked again.
  if (saturated && internal_force_bounded_) {
    check_internal_force(effort_, false, r);
    if (r.tripped) return trip(r, out);
  }

  // 8. defence in depth.
  const double internal_out = verify_output(effort_, r);
  if (r.tripped) return trip(r, out);

  r.internal_force_out = internal_out;
  r.modified = !(effort_.array() == tau.array()).all();  // before `out` (maybe `tau`) is written
  out = effort_;
  last_output_ = effort_;
  has_last_output_ = true;
  return r;
}

// The box a torque + PD command stays in, whatever the drives measure over a hold: the effort
// limits, and on a redundant robot with internal-force bounds a band ±δ about Γ narrow enough
// that no effort in it breaks them. With A = I − R [4.47] at the pose Γ was judged at and
// f = A Γ:
//   ‖A Γ'‖₂ ≤ ‖f‖₂ + ‖A‖_F ‖Γ' − Γ‖₂ ≤ ‖f‖₂ + ‖A‖_F δ √n,
//   |(A Γ')_j| ≤ |f_j| + δ Σ_i |A_ji|,
// so δ is the largest that keeps both within their bounds (0 when Γ itself is at one).
void LimitChecker::effort_box(const JointVector& tau, JointVector& box_min,
                              JointVector& box_max) const noexcept {
  const auto& lim = limits_;
  double delta = std::numeric_limits<double>::infinity();
  if (internal_force_bounded_) {
    const JointMatrix& a = effort_internal_force_projector();
    const JointVector f = a * tau;
    if (std::isfinite(lim.internal_force_norm_max)) {
      const double gain = a.norm() * std::sqrt(static_cast<double>(n_));
      if (gain > 0) delta = std::min(delta, (lim.internal_force_norm_max - f.norm()) / gain);
    }
    if (std::isfinite(lim.internal_force_component_max))
      for (int j = 0; j < n_; ++j) {
        const double row = a.row(j).cwiseAbs().sum();
        if (row > 0)
          delta = std::min(delta, (lim.internal_force_component_max - std::abs(f[j])) / row);
      }
    if (!(delta > 0)) delta = 0.0;  // at a bound (or NaN): Γ alone
  }
  for (int i = 0; i < n_; ++i) {
    box_min[i] = std::max(-lim.effort_max[i], tau[i] - delta);
    box_max[i] = std::min(lim.effort_max[i], tau[i] + delta);
    // Γ passed the checks, so it is inside; a rounding hair outside is not a reason to move it
    box_min[i] = std::min(box_min[i], tau[i]);
    box_max[i] = std::max(box_max[i], tau[i]);
  }
}

}  // namespace pkm::supervisor
