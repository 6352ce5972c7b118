#pragma once
// The safety supervisor's limit checks (ARCHITECTURE.md "Safety supervisor"): every cycle, the
// measured state and the effort the active controller asks for are checked against configured
// limits, and each violation becomes a typed Verdict. Pure: no DDS, no I/O; the supervisor
// process is a thin shell that turns verdicts into commands, stops and recorded events.
//
// One cycle:
//   check_state(seq, q, q̇, X)   the measured state the efforts answer; computes Jm, Jm⁺ and the
//                                internal-force projector R = (Jm⁺)ᵀJmᵀ [4.47] at X, once
//   check_effort(seq, Γ, out)    Γ → the command `out` to apply, or a trip
//   check_effort_at(X, seq, Γ, out)  the same for a late effort, judged at the pose X of the
//                                older state it answers (R moves with the pose)
//
// The promise of check_effort, whatever its input: either the result is not tripped and `out` is
// finite, within the effort limits, within the rate limits from the last output and within the
// internal-force bounds at the pose it is judged at (the last state's, or check_effort_at's X); or
// the result is tripped and `out` is all zeros.
// The last step of check_effort verifies this on `out` itself (defence in depth), so a bug in the
// saturation steps becomes a trip, never a bad command.
//
// Real-time: the check_* calls, reset() and set_last_output() allocate nothing, take no lock and
// throw nothing. The constructor (set-up) validates the limits and throws.
#include <array>
#include <cstdint>
#include <limits>
#include <string_view>

#include <Eigen/Core>

#include "pkm/robots/parallel_robot.h"
#include "pkm/types.h"

namespace pkm::supervisor {

/// The value that switches a bound off (where a field says so).
inline constexpr double kNoLimit = std::numeric_limits<double>::infinity();

/// What a verdict is about.
enum class Check : std::uint8_t {
  kNone,
  kWrongSize,               ///< a vector has the wrong number of entries for this robot
  kNonFinite,               ///< NaN or ±Inf in an input (or, defence in depth, in the output)
  kStaleSeq,                ///< effort answers a state older than the last checked one
  kOutOfOrderSeq,           ///< seq older than the last accepted one of the same stream
  kEffortLimit,             ///< |Γ_i| > effort_max_i
  kEffortRate,              ///< |Γ_i − last_i| / dt > effort_rate_max_i
  kJointPosition,           ///< q_i outside [q_min_i, q_max_i]
  kJointVelocity,           ///< |q̇_i| > q_dot_max_i
  kWorkspace,               ///< platform position outside the workspace
  kInternalForce,           ///< ‖(I − R)Γ‖₂ > internal_force_norm_max [4.47]
  kInternalForceComponent,  ///< |((I − R)Γ)_i| > internal_force_component_max
  kGeometry,                ///< no kinematics at the measured pose (unreachable, singular)
  kNoState,                 ///< effort without kinematics: no valid state since reset()
  /// An effort for another robot (its robot id or actuator count is not this robot's). Judged
  /// by the supervisor from the message, before any check here.
  kWrongRobot,
  /// An effort claiming a state further ahead than any the plant can have sent yet. Judged by
  /// the supervisor (it never moves the watchdog).
  kFutureSeq,
  /// Efforts saturated (clamped to a limit instead of tripping) on every cycle for longer than
  /// the graph allows: a controller that asks for more than the drives may give is not tracking.
  /// Judged by the supervisor over cycles.
  kSustainedSaturation,
#ifdef PKM_TEST_ONLY_CHECK
  /// Only in the test build that shows what adding a check takes (test/test_only_check_test.cc):
  /// this entry, its entry in limits.cc's table, and its function there.
  kTestOnly,
#endif
  /// Not a check: how many there are. A new check goes above this line, and its entry into
  /// limits.cc's table of checks (a static_assert holds the two to the same length).
  kCount,
};
/// How many Check values there are (for tables indexed by check).
inline constexpr int kCheckCount = static_cast<int>(Check::kCount);
/// Short snake_case name ("effort_limit", "out_of_order_seq", …), for logs and recordings.
std::string_view to_string(Check check) noexcept;

/// A check's entry in the one table of checks (limits.cc), written once: its name and how the
/// cell reacts to it. A graph's reactions, the loader's checks of them and the supervisor's
/// defaults all read it.
struct CheckInfo {
  std::string_view name;     ///< snake_case: logs, recordings, a graph's supervisor.reaction
  bool configurable = true;  ///< a graph's reaction may name it
  bool must_stop = false;    ///< no reaction "no stop": there is no safe effort to keep applying
  int default_stop = 1;      ///< the stop category (0, 1, 2) the graph may change; −1: no stop
                             ///< (the sample is rejected and recorded, the last command stays)
};
const CheckInfo& check_info(Check check) noexcept;

/// The name a lost controller (the supervisor's watchdog) is reported and configured as, next
/// to the checks' (a graph's reaction may name it; it must stop).
inline constexpr std::string_view kControllerLost = "controller_lost";

/// Which input (or the output) a verdict is about.
enum class Input : std::uint8_t {
  kNone,
  kSeq,            ///< the sample's seq
  kJointPosition,  ///< q
  kJointVelocity,  ///< q̇
  kPose,           ///< X
  kEffort,         ///< Γ as received, or as saturated so far
  kOutput,         ///< the final `out` (defence-in-depth verification: a failure is a bug)
};
std::string_view to_string(Input input) noexcept;

/// What to do with an effort beyond a bound.
enum class Action : std::uint8_t {
  kSaturate,  ///< bring it back within the bound (the verdict is recorded, not tripped)
  kTrip,      ///< out = 0 and the result is tripped
};

/// One violation.
struct Verdict {
  Check check = Check::kNone;
  /// Actuator index; for kWorkspace the Cartesian axis of the platform position (0 x, 1 y, 2 z;
  /// −1 for a cylinder's radius); −1 when the verdict is about a whole vector.
  int actuator = -1;
  /// The offending quantity, signed as measured: q_i, q̇_i, Γ_i, ‖Γint‖, the rate (Γ_i − last_i)/dt
  /// in units per second, the platform coordinate or radius, the non-finite entry itself, the
  /// wrong size, or the seq (as a double: exact up to 2⁵³). NaN when there is none (kGeometry,
  /// kNoState).
  double value = 0.0;
  /// The bound it broke: q_min_i or q_max_i, a magnitude bound for symmetric limits, the expected
  /// size, the oldest acceptable seq. NaN when there is none (kNonFinite, kGeometry, kNoState).
  double limit = 0.0;
  /// True when this verdict alone makes the result a trip (state verdicts and sequence verdicts
  /// always do; effort verdicts when their Action is kTrip or saturation cannot satisfy them).
  bool tripped = false;
  Input input = Input::kNone;
};

inline constexpr int kMaxVerdicts = 16;

/// The verdicts of one check_* call. Fixed capacity, no allocation.
struct CheckResult {
  std::array<Verdict, kMaxVerdicts> verdicts{};
  int count = 0;     ///< verdicts stored (≤ kMaxVerdicts)
  int overflow = 0;  ///< verdicts that did not fit (the tripping ones are kept first)
  /// `out` must not be applied; it is all zeros. True for trips and for rejected samples.
  bool tripped = false;
  /// The sample was dropped unread because of its seq (kStaleSeq / kOutOfOrderSeq only): it is
  /// `tripped` so that a caller looking only at that flag stops, but the checker's state (last
  /// seq, last output, kinematics) is unchanged, so a supervisor that tolerates late samples may
  /// keep its previous command instead of stopping.
  bool rejected = false;
  /// check_effort: `out` differs from Γ (projection [4.48] or saturation).
  bool modified = false;
  int first_trip = -1;  ///< index in `verdicts` of the first tripping verdict, −1 if none
  /// check_state: the kinematics at X (kOk when X was not usable, see the verdicts).
  robots::GeometryStatus geometry = robots::GeometryStatus::kOk;
  /// check_effort: ‖(I − R)Γ‖₂ of the received effort and of `out` (0 on non-redundant robots;
  /// NaN when not computed because the sample tripped first). For supervisor/status.
  double internal_force_in = 0.0;
  double internal_force_out = 0.0;

  /// RT. Stores `v`. When full: counts the overflow and, if `v` trips, it replaces the latest
  /// non-tripping verdict (so the tripping ones are kept, in order of arrival).
  void add(const Verdict& v) noexcept;
  /// RT. Back to "no verdict" (the array is not cleared).
  void clear() noexcept;
  /// The first stored verdict with this check, or nullptr.
  const Verdict* find(Check check) const noexcept;
  /// The verdict that made the result a trip (a blank one if none was stored).
  Verdict trip_verdict() const noexcept {
    return first_trip >= 0 ? verdicts[first_trip] : Verdict{};
  }
  const Verdict* begin() const noexcept { return verdicts.data(); }
  const Verdict* end() const noexcept { return verdicts.data() + count; }
};

/// Where the platform may be: checked on ParallelRobot::platform_position(X) (x, y, z in m; the
/// axes a robot lacks are 0, e.g. z on the horizontal Dual-V).
struct Workspace {
  enum class Shape : std::uint8_t { kNone, kBox, kCylinder };
  Shape shape = Shape::kNone;
  /// kBox: box_min ≤ P ≤ box_max per axis (m).
  Eigen::Vector3d box_min = Eigen::Vector3d::Constant(-kNoLimit);
  Eigen::Vector3d box_max = Eigen::Vector3d::Constant(kNoLimit);
  /// kCylinder: vertical axis through cylinder_center_xy, |P_xy − center| ≤ radius,
  /// z_min ≤ P_z ≤ z_max (m).
  double cylinder_radius = kNoLimit;
  Eigen::Vector2d cylinder_center_xy = Eigen::Vector2d::Zero();
  double z_min = -kNoLimit;
  double z_max = kNoLimit;
};

/// Every bound the checker applies. Per-actuator vectors have n entries (N·m or N; rad or m).
/// ±Inf switches a bound off where the comment says so.
struct Limits {
  JointVector effort_max;  ///< |Γ_i| ≤ effort_max_i, finite > 0
  Action effort_action = Action::kSaturate;
  JointVector effort_rate_max;  ///< |Γ_i − last_i| ≤ effort_rate_max_i · dt, per second, +inf = off
  Action effort_rate_action = Action::kSaturate;
  JointVector q_min, q_max;  ///< q_min_i ≤ q_i ≤ q_max_i (±inf = off); always trips
  JointVector q_dot_max;     ///< |q̇_i| ≤ q_dot_max_i (+inf = off); always trips
  Workspace workspace;       ///< always trips
  /// Γ* = RΓ [4.48] before the internal-force check (no effect on non-redundant robots, R = I).
  bool project_internal_forces = false;
  double internal_force_norm_max = kNoLimit;       ///< ‖(I − R)Γ‖₂ bound, +inf = off
  double internal_force_component_max = kNoLimit;  ///< each |((I − R)Γ)_i|, +inf = off
  Action internal_force_action = Action::kTrip;
};

/// The limits a supervisor starts from, for `robot`:
/// - effort_max = robot.effort_limits(), saturate: what the drives do (and what sim::PlantSide's
///   saturation does), so that the distributed cell computes what the in-process loop does.
/// - q_min/q_max = each chain's joint range from the description: the model's own range, outside
///   which the inverse geometry declares a pose unreachable.
/// - workspace = the box of the description (home + workspace_min … workspace_max), the one in
///   which reachability and conditioning were verified and which contains every thesis
///   trajectory with margin; beyond it nothing was verified.
/// - off: rate limits, q̇ limits and internal-force bounds (the thesis gives no values: they are
///   properties of the drives and the mechanism, to be stated by the scenario), and the
///   projection: the controllers already apply Γ* = RΓ [4.48] on redundant robots by default
///   ("project_internal_forces" in controller.h), and projecting again here would change the
///   applied effort in the last digits (R·RΓ ≠ RΓ in floating point) and hide a controller that
///   produces internal forces instead of bounding them.
Limits default_limits(const robots::ParallelRobot& robot);

/// Per-cycle limit checks for one robot. Holds a reference to `robot`, which must outlive it.
/// Not thread-safe: one checker per supervisor loop (it keeps the last seqs, the last output and
/// the kinematics of the last state).
class LimitChecker {
 public:
  static constexpr int kMaxVerdicts = supervisor::kMaxVerdicts;

  /// Validates sizes and signs; throws std::invalid_argument naming the field, e.g.
  /// "limits.effort_max[2] = -1: expected a finite value > 0". `dt` is the control period (s) the
  /// rate limits are applied over.
  LimitChecker(const robots::ParallelRobot& robot, Limits limits, double dt);

  /// RT. Checks the measured state and prepares the effort checks of this cycle.
  /// - seq < the last checked state's seq: kOutOfOrderSeq, rejected (dropped unread).
  /// - Otherwise every check runs and every verdict trips: sizes, finiteness (one verdict per
  ///   vector, for its first non-finite entry), joint position and velocity limits, workspace,
  ///   and the kinematics at X (Jm, Jm⁺, R [4.47]); their failure is a kGeometry trip and leaves
  ///   the next efforts without kinematics (kNoState) until a state with a usable pose.
  const CheckResult& check_state(std::uint64_t seq, const JointVector& q, const JointVector& q_dot,
                                 const PoseVector& X) noexcept;

  /// RT. Checks the effort Γ = `tau` that answers state `effort_seq` and writes the command to
  /// apply into `out` (n entries; `out` may be `tau` itself). In order:
  ///  1. seq: effort_seq + `late_cycles` < the last checked state's seq → kStaleSeq (a realtime
  ///     supervisor may forward an effort a bounded number of cycles late, for its own state:
  ///     the drives run it at its age); effort_seq < the last accepted effort seq →
  ///     kOutOfOrderSeq. Either: rejected (dropped unread, state unchanged). Equal seqs are
  ///     accepted (a controller answering the same state again), and so is an effort answering a
  ///     state newer than the last checked one (realtime mode can deliver it first); its checks use
  ///     the last checked state's kinematics (a late one's belong at its own pose:
  ///     check_effort_at). seq is a 64-bit counter that never wraps in practice
  ///     (10 kHz for 58 million years): a wrap is a jump back in time and is rejected.
  ///  2. validity: no kinematics (kNoState), wrong size, non-finite entries → trip.
  ///  3. projection Γ ← RΓ [4.48] when project_internal_forces.
  ///  4. internal force (I − R)Γ: norm and components; saturate = scale the internal part down
  ///     to the bound (the platform wrench JmᵀΓ is unchanged), or trip.
  ///  5. effort limit: saturate = clamp each actuator, as the drives do, or trip.
  ///  6. rate limit from the last output: saturate = clamp the change to ± rate·dt (within the
  ///     effort limit; a window that cannot meet both trips), or trip. The first effort after
  ///     construction or reset() has no last output and is not rate-limited.
  ///  7. on redundant robots, clamping one actuator (5, 6) moves Γ off the range of Jm and
  ///     creates an internal force: it is checked again, and a bound it now breaks trips
  ///     (undoing it would break 5 or 6 again).
  ///  8. defence in depth: `out` is verified against every bound (kOutput verdicts trip).
  /// A tripping stage ends the checks (its own verdicts are all reported). After a trip the last
  /// output is 0 (what `out` says to apply); call set_last_output if something else is applied.
  const CheckResult& check_effort(std::uint64_t effort_seq, const JointVector& tau,
                                  JointVector& out, std::uint64_t late_cycles = 0) noexcept;

  /// RT. check_effort for an effort that answers an older state than the last checked one (a late
  /// effort, forwarded as the command for its own state: `late_cycles`), at that state's pose
  /// `X_at`, which the caller kept: the internal-force stages (3, 4, 7, 8) use A = I − R at X_at
  /// [4.47], the pose of the state the command answers, since R moves with the pose — at the last
  /// state's pose a late effort's internal force is not bounded. No kinematics at X_at (wrong
  /// size, non-finite, unreachable, singular): a kGeometry trip (after the seq stage, as kNoState).
  /// The last state's kinematics stay those of the next check_effort.
  const CheckResult& check_effort_at(const PoseVector& X_at, std::uint64_t effort_seq,
                                     const JointVector& tau, JointVector& out,
                                     std::uint64_t late_cycles = 0) noexcept;

  /// RT. Forgets the last seqs, the last output and the kinematics (a new run).
  void reset() noexcept;
  /// RT. The effort actually applied, when it did not come from check_effort (a controlled stop,
  /// a held command after a rejected sample): the rate limit continues from it. Returns false and
  /// changes nothing when `applied` has the wrong size or a non-finite entry.
  bool set_last_output(const JointVector& applied) noexcept;

  /// RT. The box [box_min, box_max] about an effort `out` that passed check_effort within which
  /// every effort still keeps the effort limits and (redundant robots) the internal-force bounds
  /// at the pose `out` was judged at: what a torque + PD command's drives may apply over a hold.
  void effort_box(const JointVector& out, JointVector& box_min,
                  JointVector& box_max) const noexcept;

  const Limits& limits() const noexcept { return limits_; }
  const robots::ParallelRobot& robot() const noexcept { return *robot_; }
  double dt() const noexcept { return dt_; }
  bool has_last_output() const noexcept { return has_last_output_; }
  const JointVector& last_output() const noexcept { return last_output_; }
  /// True when the last checked state gave kinematics (the efforts can be checked).
  bool has_kinematics() const noexcept { return has_kinematics_; }
  /// I − R at the last checked state's pose [4.47] (n×n; zeros on non-redundant robots).
  const JointMatrix& internal_force_projector() const noexcept { return internal_projector_; }
  /// I − R at the pose the last check_effort / check_effort_at judged at [4.47]: the one a
  /// command built from its `out` must be bounded with (a torque + PD command's effort box).
  const JointMatrix& effort_internal_force_projector() const noexcept {
    return at_answered_pose_ ? answered_internal_projector_ : internal_projector_;
  }

 private:
  /// Kinematics at X (Ẋ = 0) into `k`, R and A = I − R [4.47] (A = 0 on non-redundant robots).
  robots::GeometryStatus kinematics_at(const PoseVector& X, robots::Kinematics& k, JointMatrix& R,
                                       JointMatrix& A) const noexcept;
  /// check_effort's stages, at effort_internal_force_projector()'s pose.
  const CheckResult& judge_effort(std::uint64_t effort_seq, const JointVector& tau,
                                  JointVector& out, std::uint64_t late_cycles) noexcept;
  /// Adds kWrongSize / kNonFinite verdicts for `v`; true when it is usable.
  template <typename Vector>
  bool check_input(const Vector& v, int expected_size, Input input, CheckResult& r) noexcept;
  void check_workspace(const PoseVector& X, CheckResult& r) const noexcept;
  /// Internal-force bounds on Γ; scales its internal part when `may_saturate` and the action
  /// says so. Returns ‖(I − R)Γ‖₂ before any scaling.
  double check_internal_force(JointVector& effort, bool may_saturate, CheckResult& r) noexcept;
  /// Step 5; true when it changed `effort`.
  bool saturate_effort(JointVector& effort, CheckResult& r) noexcept;
  /// Step 6; true when it changed `effort`.
  bool saturate_rate(JointVector& effort, CheckResult& r) noexcept;
  /// Step 8: every bound on `effort` as it will be applied. Returns ‖(I − R)Γ‖₂.
  double verify_output(const JointVector& effort, CheckResult& r) noexcept;
  const CheckResult& trip(CheckResult& r, JointVector& out) noexcept;

  const robots::ParallelRobot* robot_;
  Limits limits_;
  double dt_;
  int n_;
  bool redundant_;
  bool rate_limited_;            // some effort_rate_max_i is finite
  bool internal_force_bounded_;  // redundant robot with a finite internal-force bound
  JointVector effort_step_max_;  // effort_rate_max · dt: largest change per sample

  // The last checked state.
  bool has_state_ = false;
  std::uint64_t state_seq_ = 0;
  bool has_kinematics_ = false;
  robots::Kinematics kinematics_;
  PoseVector zero_rate_;
  JointMatrix projector_;           // R [4.47]
  JointMatrix internal_projector_;  // I − R

  // check_effort_at: the pose of the older state the effort answers, and whether it is in use.
  bool at_answered_pose_ = false;
  bool has_answered_kinematics_ = false;
  robots::Kinematics answered_kinematics_;
  JointMatrix answered_projector_, answered_internal_projector_;

  // The effort stream.
  bool has_effort_seq_ = false;
  std::uint64_t effort_seq_ = 0;
  bool has_last_output_ = false;
  JointVector last_output_;

  JointVector effort_;    // Γ through the stages (so that `out` may alias `tau`)
  JointVector internal_;  // (I − R)Γ
  CheckResult state_result_, effort_result_;
};

}  // namespace pkm::supervisor
