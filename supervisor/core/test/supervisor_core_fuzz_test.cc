// SupervisorCore under random interleavings of what its process can receive: states (repeated,
// late, jumping, from the future, of another robot, corrupt, with the drives' fault), efforts
// of any controller id, seq, size and value (NaN, far over the limit), operator requests (stop
// of any category or a bad one, reset, swap to anyone), DDS health changes and missed cycles.
// After every call it asserts the core's promises:
//   1. every command is finite; a MODE_RUN command is within the effort limits, within the rate
//      limit from the previous command when that one applied torque, and within the
//      internal-force bound at its state's pose;
//   2. once stopped (torque off), torque never returns without an accepted reset, and a hold
//      never resumes without one;
//   3. a hold never commands torque on a state that drifted beyond its bound;
//   4. the real-time calls allocate nothing (where allocations are counted);
//   5. commands leave in seq order, none for a state older than late_effort_cycles (realtime),
//      each carrying the measurement of the state it answers;
//   6. no effort of an intruder — another writer under an id its own writer holds — is ever
//      applied (each id's writer restarts now and then: gone, a new one).
// PKM_FUZZ_SEED=… reproduces a run; PKM_FUZZ_STEPS=… changes its length (default 10⁶ calls per
// robot).
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <random>

#include <gtest/gtest.h>

#include "pkm/robots/catalogue.h"
#include "pkm/supervisor/supervisor_core.h"
#ifdef PKM_COUNT_ALLOCATIONS
#include "pkm/testing/allocation_counter.h"
#endif

namespace pkm::supervisor {
namespace {

constexpr std::uint64_t kRobotId = 3;
#ifdef PKM_COUNT_ALLOCATIONS
// Set inside a real-time call: in gdb, `break malloc if in_rt` finds an allocation.
volatile bool in_rt = false;
#endif

std::uint64_t env_or(const char* name, std::uint64_t otherwise) {
  const char* v = std::getenv(name);
  return v != nullptr ? std::strtoull(v, nullptr, 0) : otherwise;
}

// The outputs, checked as they leave (no allocation: nothing is kept but the last command).
struct Checked : SupervisorOutputs {
  const robots::ParallelRobot* robot = nullptr;
  const Limits* limits = nullptr;
  const SupervisorConfig* config = nullptr;
  double dt = 0;
  int n = 0;
  const SupervisorCore* core = nullptr;
  const msg::JointState* state = nullptr;  // the core's newest state, as the fuzz sent it
  bool state_corrupt = false;
  PoseVector hold_pose;  // the pose at which the hold began
  bool latched = false;  // stopped, no reset accepted since
  bool have_previous = false;
  msg::Command previous;
  double intruder_marker = 0;  // the intruder's tau[0], exactly (a genuine effort never has it)
  long long commands = 0, run_commands = 0, violations = 0;
  std::string first_violation;

  // printf-style into a fixed buffer, so that finding a violation inside a real-time call
  // allocates nothing there; the first one's message does, and that is the fuzz's own, not
  // counted (not_counted) — every other allocation in the call still is.
  void fail(const char* format, ...) __attribute__((format(printf, 2, 3))) {
    if (violations++ > 0) return;
    char what[200];
    va_list args;
    va_start(args, format);
    std::vsnprintf(what, sizeof what, format, args);
    va_end(args);
#ifdef PKM_COUNT_ALLOCATIONS
    const testing::AllocationScope scope;
#endif
    first_violation = std::string(what) + " (seq " + std::to_string(state ? state->seq() : 0) +
                      ", mode " + to_string(core->mode()) + ")";
#ifdef PKM_COUNT_ALLOCATIONS
    not_counted += static_cast<long long>(scope.allocations());
#endif
  }
  long long not_counted = 0;  // allocations of fail() itself
  // The genuine states sent, by seq modulo their count: what a command's q_at must be.
  struct Sent {
    long long seq = -1;
    std::array<double, kMaxActuators> q{};
    std::array<double, 4> x{};
    bool corrupt = false;
  };
  std::array<Sent, 64> sent{};
  // A digest (FNV-1a) of every output in order: two builds of the core that behave the same give
  // the same digest for one seed (what a refactoring is checked with).
  std::uint64_t digest = 1469598103934665603ull;
  void fold(const void* data, std::size_t size) {
    for (std::size_t i = 0; i < size; ++i)
      digest = (digest ^ static_cast<const unsigned char*>(data)[i]) * 1099511628211ull;
  }
  template <typename T>
  void fold(const T& value) {
    fold(&value, sizeof value);
  }
  void fold_text(std::string_view text) {
    fold(text.data(), text.size());
  }
  template <typename Array>
  void fold_first(const Array& a, int count) {
    for (int i = 0; i < count; ++i) fold(a[i]);
  }
  void fold_command(const msg::Command& c) {
    fold(c.seq()), fold(c.mode()), fold(c.control()), fold(c.horizon_s());
    for (const auto* a : {&c.tau(), &c.tau_min(), &c.tau_max(), &c.kp(), &c.kd(), &c.qd_dot(),
                          &c.qd_ddot(), &c.q_at(), &c.qdot_at()})
      fold_first(*a, n);
  }
  void command(const msg::Command& c) override {
    ++commands;
    fold_command(c);
    if (have_previous && c.seq() < previous.seq())
      fail("a command for an older state than one sent");
    if (const Sent& st = sent[c.seq() % sent.size()]; st.seq == static_cast<long long>(c.seq()))
      for (int i = 0; i < n; ++i)
        if (!(c.q_at()[i] == st.q[i]) && !std::isnan(st.q[i]))
          fail("a command's q_at is not its state's measurement at actuator %d", i);
    if (c.mode() == msg::MODE_RUN && core->seq() - static_cast<long long>(c.seq()) >
                                         (config->realtime ? config->late_effort_cycles : 0))
      fail("a command for a state older than late_effort_cycles");
    for (int i = 0; i < n; ++i)
      if (!std::isfinite(c.tau()[i])) fail("non-finite command");
    for (int i = 0; i < n; ++i)  // what the drives run over a miss: sane, a box about tau
      if (!(c.kp()[i] >= 0) || !(c.kd()[i] >= 0) || !std::isfinite(c.kp()[i] + c.kd()[i]) ||
          !std::isfinite(c.qd_dot()[i] + c.qd_ddot()[i] + c.qd_delta_h()[i] + c.qd_dot_h()[i] +
                         c.qd_ddot_h()[i]) ||
          !(c.tau_min()[i] <= c.tau()[i] && c.tau()[i] <= c.tau_max()[i]) ||
          (c.mode() != msg::MODE_RUN && (c.tau_min()[i] != 0 || c.tau_max()[i] != 0)))
        fail("a drive command outside its contract at actuator %d", i);
    if (c.mode() == msg::MODE_RUN) {
      ++run_commands;
      if (c.tau()[0] == intruder_marker) fail("an intruder's effort was applied");
      for (int i = 0; i < n; ++i)  // no effort the drives can reach breaks the effort limit
        if (std::max(-c.tau_min()[i], c.tau_max()[i]) > limits->effort_max[i] * (1 + 1e-9))
          fail("the drive box leaves the effort limit at actuator %d", i);
      if (latched) fail("torque after a latched stop without a reset");
      for (int i = 0; i < n; ++i) {
        if (std::abs(c.tau()[i]) > limits->effort_max[i] * (1 + 1e-9))
          fail("effort limit broken at actuator %d", i);
        // From what the drives applied: the previous command's effort, zero after torque off.
        const double base = previous.mode() == msg::MODE_RUN ? previous.tau()[i] : 0.0;
        if (have_previous && previous.seq() != c.seq() &&
            std::abs(c.tau()[i] - base) > limits->effort_rate_max[i] * dt * (1 + 1e-9) + 1e-12)
          fail("rate limit broken at actuator %d", i);
      }
      if (core->mode() == Mode::kHolding && !state_corrupt && state && c.seq() == state->seq()) {
        PoseVector X(robot->num_dof());
        for (int i = 0; i < X.size(); ++i) X[i] = state->x()[i];
        if ((X.head<3>() - hold_pose.head<3>()).norm() >
            config->hold_drift_max_m * (1 + 1e-9) + 1e-9)
          fail("a drifted hold commanded torque");
      }
      // On the pose of the state the command answers (lockstep waits for standbys: the fuzz may
      // have sent later states, which the core ignored, by then).
      const Sent& answered = sent[c.seq() % sent.size()];
      if (std::isfinite(limits->internal_force_norm_max) &&
          answered.seq == static_cast<long long>(c.seq()) && !answered.corrupt) {
        PoseVector X(robot->num_dof());
        for (int i = 0; i < X.size(); ++i) X[i] = answered.x[i];
        robots::Kinematics k;
        if (robot->try_kinematics_from_pose(X, PoseVector::Zero(X.size()), k) ==
            robots::GeometryStatus::kOk) {
          JointMatrix R;
          robot->internal_force_projector(k, R);
          JointVector tau(n);
          for (int i = 0; i < n; ++i) tau[i] = c.tau()[i];
          const double internal = ((JointMatrix::Identity(n, n) - R) * tau).norm();
          if (internal > limits->internal_force_norm_max * (1 + 1e-6) + 1e-9)
            fail("internal force bound broken: %f", internal);
          // The worst case over the hold: ‖(I − R)Γ‖ is convex, so its largest over the box is
          // at a corner; every corner within the bound.
          for (int corner = 0; corner < (1 << n); ++corner) {
            for (int i = 0; i < n; ++i)
              tau[i] = (corner >> i) & 1 ? c.tau_max()[i] : c.tau_min()[i];
            const double worst = ((JointMatrix::Identity(n, n) - R) * tau).norm();
            if (worst > limits->internal_force_norm_max * (1 + 1e-6) + 1e-9)
              fail("a corner of the drive box breaks the internal force bound: %f", worst);
          }
        }
      }
    }
    previous = c;
    have_previous = true;
  }
  void rejection(const msg::Rejection& r) override {
    fold(r.seq()), fold(r.state_seq()), fold(r.count()), fold(r.reason()), fold(r.actuator());
    fold(r.value()), fold(r.limit()), fold_text(r.check().c_str()),
        fold_text(r.controller_id().c_str());
  }
  void event(const SupervisorEvent& e) override {
    if (e.text[0] == '\0') fail("an event without text");
    fold(e.reason), fold(e.stop), fold(e.seq), fold(e.actuator), fold(e.value), fold(e.limit);
    fold_text(e.text.data());
  }
  void mode_changed(std::string_view why) override {
    fold(core->mode()), fold_text(why);
  }
  void note(std::string_view text) override {
    fold_text(text);
  }
  void resume(const msg::Resume& r) override {
    fold(r.segment()), fold(r.pause_seq()), fold(r.resume_seq()), fold(r.reentry_cycles());
    if (r.segment() != core->resumption().segment())
      fail("a resume announced another segment than the core's");
    resume_seq = static_cast<long long>(r.resume_seq());
  }
  long long resume_seq = -1;  // of the newest resume announced
  void active(const msg::ActiveController& a) override {
    fold(a.seq()), fold(a.reason()), fold_text(a.controller_id().c_str());
    if (core->controllers().active_id() != a.controller_id().c_str())
      fail("an active controller announced that is not the core's");
    if (a.reason() != msg::REASON_SWAP && a.reason() != msg::REASON_FAILOVER)
      fail("an active controller announced without a swap or failover");
    ++actives;
  }
  long long actives = 0;
};

class CoreFuzzer {
 public:
  CoreFuzzer(std::string_view robot_name, std::uint64_t seed)
      : robot_(robots::make_robot(robot_name)),
        n_(robot_.num_actuators()),
        m_(robot_.num_dof()),
        dt_(1.0 / robot_.description().control_rate_hz),
        rng_(seed) {}

  void run(long long calls) {
    while (performed < calls)
      performed += run_one_core(std::min<long long>(calls - performed, integer(2'000, 20'000)));
  }
  Checked checked;
  long long performed = 0, cores = 0, stops = 0, holds = 0, resets = 0, resumed = 0,
            allocations = 0, late_forwarded = 0, failovers = 0, foreign = 0, refused_starts = 0;

 private:
  bool chance(double p) { return std::uniform_real_distribution<double>(0, 1)(rng_) < p; }
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  long long integer(long long a, long long b) {
    return std::uniform_int_distribution<long long>(a, b)(rng_);
  }

  SupervisorConfig random_config() {
    SupervisorConfig c;
    c.limits = default_limits(robot_);
    c.limits.effort_max *= uniform(0.3, 1.0);
    c.limits.effort_action = chance(0.5) ? Action::kTrip : Action::kSaturate;
    if (chance(0.7)) {
      c.limits.effort_rate_max = c.limits.effort_max * uniform(20.0, 2000.0);
      c.limits.effort_rate_action = chance(0.5) ? Action::kTrip : Action::kSaturate;
    }
    if (n_ > m_ && chance(0.7)) {
      c.limits.internal_force_norm_max = uniform(0.5, 5.0);
      c.limits.internal_force_action = chance(0.5) ? Action::kTrip : Action::kSaturate;
      c.limits.project_internal_forces = chance(0.3);
    }
    c.stop1.category = 1;
    c.stop2.category = 2;
    c.dt = dt_;
    c.samples = integer(200, 1'000'000);
    c.robot_id = kRobotId;
    c.realtime = chance(0.5);
    c.deadline_cycles = static_cast<int>(integer(1, 20));
    c.late_effort_cycles = static_cast<int>(integer(0, c.deadline_cycles));
    c.hold_drift_max_m = uniform(0.0005, 0.005);
    c.swap_handover_s = chance(0.3) ? 0.0 : uniform(0.0, 0.1);
    // Lockstep: a silent standby holds a command this long (fuzz time), then is out of step.
    c.standby_wait_s = chance(0.5) ? uniform(0.001, 0.05) : 1.0;
    c.sustained_saturation_s = uniform(dt_, 0.3);
    c.resume_lead_s = uniform(dt_, 0.05);  // short: resumes complete within a core's calls
    for (int i = 0; i < kCheckCount; ++i)
      if (chance(0.2)) c.reactions.by_check[i] = static_cast<msg::StopCategory>(integer(0, 3));
    // What the graph loader refuses: these must stop.
    for (Check always : {Check::kNonFinite, Check::kWrongSize, Check::kWrongRobot, Check::kGeometry,
                         Check::kWorkspace, Check::kSustainedSaturation})
      if (c.reactions.of(always) == msg::STOP_NONE)
        c.reactions.by_check[static_cast<int>(always)] = msg::STOP_CAT0;
    c.reactions.controller_lost = static_cast<msg::StopCategory>(integer(1, 3));
    c.controllers = {"a", "b"};
    c.active = chance(0.5) ? "a" : "b";
    // Half the runs with the other controller as hot standby: failovers under the same invariants.
    if (chance(0.5)) c.failover = {c.active == "a" ? "b" : "a"};
    c.failover_after_cycles = static_cast<int>(integer(1, c.deadline_cycles));
    return c;
  }

  PoseVector pose_near(const PoseVector& X, double step) {
    const auto& d = robot_.description();
    PoseVector offset = X - robot_.home_pose();
    for (int i = 0; i < m_; ++i)
      offset[i] = std::clamp(offset[i] + uniform(-step, step), 0.4 * d.workspace_min[i],
                             0.4 * d.workspace_max[i]);
    return robot_.home_pose() + offset;
  }

  template <typename Call>
  void rt(Call&& call) {
#ifdef PKM_COUNT_ALLOCATIONS
    const long long not_counted = checked.not_counted;
    const testing::AllocationScope scope;
    in_rt = true;
    call();
    in_rt = false;
    allocations +=
        static_cast<long long>(scope.allocations()) - (checked.not_counted - not_counted);
#else
    call();
#endif
  }

  long long run_one_core(long long calls) {
    const SupervisorConfig config = random_config();
    Checked& out = checked;  // per core: everything but the violations found so far
    out.latched = out.have_previous = out.state_corrupt = false;
    out.sent.fill({});
    out.resume_seq = -1;
    out.robot = &robot_;
    out.dt = dt_;
    out.n = n_;
    SupervisorCore core(robot_, config, out);
    ++cores;
    out.limits = &config.limits;
    out.config = &config;
    out.core = &core;
    msg::JointState state;
    state.robot_id(kRobotId);
    state.actuator_count(static_cast<std::uint16_t>(n_));
    state.pose_count(static_cast<std::uint16_t>(m_));
    out.state = &state;
    PoseVector X = robot_.home_pose();
    JointVector q = robot_.inverse_geometry(X);
    long long seq = 0;
    std::int64_t now = 1'000'000'000;
    bool drive_fault = false;
    Mode before = core.mode();
    bool reset_accepted = false;
    msg::Effort effort;
    const char* ids[] = {"a", "b", "zz"};
    // Each id's own writer (a new one after a restart) and whether it wrote since; an intruder.
    std::uint64_t own[] = {1, 2, 3}, next_writer = 4;
    bool bound[] = {false, false, false};
    constexpr std::uint64_t kIntruder = 99;
    out.intruder_marker = 0.0123456789 * robot_.effort_limits()[0];
    // Half the cores are calm (faults 20 times rarer, steady efforts): their stops reach
    // standstill, holds and resumes happen.
    const bool calm = chance(0.5);
    const double fault = calm ? 0.05 : 1.0;
    JointVector steady(n_);
    for (int i = 0; i < n_; ++i) steady[i] = calm ? uniform(-0.05, 0.05) : 0.0;
    long long call = 0;
    for (; call < calls && !core.done(); ++call) {
      const double pick = uniform(0, 1);
      if (pick < 0.3) {  // a state
        bool next = true;
        if (chance(0.9)) {
          ++seq;
          now += static_cast<std::int64_t>(dt_ * 1e9 * uniform(0.5, 2.0));
        } else if (chance(0.3)) {
          const long long jump = integer(2, 60);
          seq += jump;
          now += static_cast<std::int64_t>(jump * dt_ * 1e9);
        } else {
          next = false;  // the same state again (one seq, one content)
        }
        // The platform mostly rests or creeps (so that stops reach standstill), sometimes jumps.
        if (next && chance(0.05 * fault)) {
          X = pose_near(X, chance(0.2) ? 0.01 : 0.0005);
          if (robot_.try_inverse_geometry(X, q) != robots::GeometryStatus::kOk) {
            X = robot_.home_pose();
            q = robot_.inverse_geometry(X);
          }
        }
        if (chance(0.002 * fault)) drive_fault = !drive_fault;
        long long sent = seq;
        if (chance(0.005 * fault)) sent = integer(0, 1LL << 62);  // from the future (or the past)
        state.seq(static_cast<std::uint64_t>(sent));
        state.stamp_ns(now);
        state.robot_id(chance(0.005 * fault) ? kRobotId + 1 : kRobotId);
        state.flags(drive_fault ? msg::STATE_FLAG_DRIVE_FAULT | msg::STATE_FLAG_BRAKES_ON
                                : msg::STATE_FLAG_TORQUE_ON);
        for (int i = 0; i < n_; ++i) {
          state.q()[i] = q[i];
          state.qdot()[i] = chance(1 - 0.1 * fault) ? 0.0 : uniform(-2.0, 2.0);
        }
        for (int i = 0; i < m_; ++i) state.x()[i] = X[i];
        out.state_corrupt = false;
        if (chance(0.01 * fault)) {
          state.q()[integer(0, n_ - 1)] = chance(0.5) ? std::nan("") : uniform(-10.0, 10.0);
          out.state_corrupt = true;
        }
        // What a command for it must carry (a repeat keeps the first one's content).
        if (next && sent == seq && state.robot_id() == kRobotId) {
          auto& rec = out.sent[static_cast<std::size_t>(seq) % out.sent.size()];
          rec.seq = seq;
          for (int i = 0; i < n_; ++i) rec.q[i] = state.q()[i];
          for (int i = 0; i < m_; ++i) rec.x[i] = state.x()[i];
          rec.corrupt = out.state_corrupt;
        }
        rt([&] { core.on_state(state, now); });
      } else if (pick < 0.75) {  // an effort
        effort.controller_id(
            ids[chance(0.8) ? (core.controllers().active_id() == "a" ? 0 : 1) : integer(0, 2)]);
        // Mostly a cycle or two either side of the newest state; now and then much later.
        long long claimed = seq + (chance(0.9) ? integer(-3, 2) : integer(-25, 0));
        if (chance(0.01 * fault)) claimed = integer(-5, 1LL << 62);
        effort.seq(static_cast<std::uint64_t>(claimed));
        effort.ready(chance(1 - 0.03 * fault));
        // Mostly on the reference in force; sometimes on one a resume replaced, or a made-up one.
        effort.segment(chance(1 - 0.05 * fault) ? core.resumption().segment()
                                                : static_cast<std::uint32_t>(integer(0, 3)));
        effort.robot_id(chance(0.01 * fault) ? kRobotId + 1 : kRobotId);
        effort.actuator_count(
            static_cast<std::uint16_t>(chance(0.01 * fault) ? integer(0, 6) : n_));
        effort.stamp_ns(now);
        // Calm: a steady effort with a little noise (stops reach standstill and hold); else
        // anything up to three times the limit.
        const double scale = chance(0.1 * fault) ? 3.0 : 0.8 * fault;
        for (int i = 0; i < kMaxActuators; ++i)
          effort.tau()[i] = (steady[std::min(i, n_ - 1)] + uniform(-scale, scale)) *
                            robot_.effort_limits()[std::min(i, n_ - 1)];
        if (chance(0.01 * fault)) effort.tau()[integer(0, n_ - 1)] = std::nan("");
        // The law's PD part and reference for the drives: sane, or now and then negative or NaN.
        for (int i = 0; i < kMaxActuators; ++i) {
          effort.kp()[i] = uniform(0, 2000);
          effort.kd()[i] = uniform(0, 50);
          effort.qd_dot()[i] = uniform(-5, 5);
          effort.qd_ddot()[i] = uniform(-100, 100);
          effort.qd_delta_h()[i] = uniform(-0.2, 0.2);
          effort.qd_dot_h()[i] = uniform(-5, 5);
          effort.qd_ddot_h()[i] = uniform(-100, 100);
        }
        effort.horizon_s(chance(0.5) ? 0.0 : uniform(0, 0.1));
        if (chance(0.005 * fault)) effort.kp()[integer(0, n_ - 1)] = -1.0;
        if (chance(0.005 * fault)) effort.qd_dot_h()[integer(0, n_ - 1)] = std::nan("");
        const std::string_view named = effort.controller_id().c_str();
        const int id = named == "a" ? 0 : named == "b" ? 1 : 2;
        // An intruder under an id its own writer holds (before that, a plain cell cannot tell
        // who is genuine: writer_binding.h).
        const bool intrude = bound[id] && chance(0.01 * fault);
        if (intrude) effort.tau()[0] = out.intruder_marker;
        const std::uint64_t writer = intrude ? kIntruder : own[id];
        bound[id] = bound[id] || !intrude;
        rt([&] { core.on_effort(effort, now, writer); });
        if (chance(0.0005)) {  // a controller restarted: its writer gone, a new one
          const int c = static_cast<int>(integer(0, 2));
          rt([&] { core.on_writer_gone(own[c]); });
          own[c] = next_writer++;
          bound[c] = false;
        }
        if (chance(0.002)) rt([&] { core.on_writer_gone(kIntruder); });
      } else if (pick < (calm ? 0.998 : 0.97)) {  // a step of the loop
        SupervisorLink link{now, chance(0.02 * fault) ? 0 : 1, chance(0.01 * fault) ? 1 : 0,
                            chance(0.005 * fault) ? 1 : 0};
        rt([&] { core.step(link); });
      } else {  // an operator
        const SupervisorLink link{now, 1, 0, 0};
        const double r = uniform(0, 1);
        if (r < 0.3) {
          const char* args[] = {"0", "1", "2", "", "x", "3"};
          // A stop cancels a reset still waiting for the drives.
          if (core.request(msg::VERB_STOP, args[integer(0, 5)], "fuzz", link).ok)
            reset_accepted = false;
        } else if (r < 0.8) {
          if (core.request(msg::VERB_RESET, "", "fuzz", link).ok) {
            reset_accepted = true;
            out.latched = false;
            ++resets;
          }
        } else {
          // Now, or at a cycle ahead (some of them passed or beyond the run: refused).
          const auto at = chance(0.5) ? 0 : static_cast<std::uint64_t>(integer(0, 3000));
          core.request(msg::VERB_SWAP, ids[integer(0, 2)], "fuzz", link, at);
        }
      }
      // Mode changes: a stop latches; leaving stopped or holding takes an accepted reset.
      const Mode now_mode = core.mode();
      if (now_mode != before) {
        if ((before == Mode::kStopped || before == Mode::kHolding) && now_mode == Mode::kRunning) {
          if (!reset_accepted) out.fail("resumed without a reset");
          if (out.state && static_cast<long long>(out.state->seq()) < out.resume_seq)
            out.fail("resumed before the resume cycle");
          ++resumed;
        }
        if (now_mode == Mode::kStopped) {
          out.latched = true;
          reset_accepted = false;
          ++stops;
        }
        if (now_mode == Mode::kHolding) {
          ++holds;
          out.hold_pose.resize(m_);
          for (int i = 0; i < m_; ++i) out.hold_pose[i] = state.x()[i];
          reset_accepted = false;
        }
        if (now_mode == Mode::kRunning) reset_accepted = false;
        before = now_mode;
      }
    }
    late_forwarded += core.counts().late_forwarded;
    failovers += core.counts().failovers;
    foreign += core.counts().foreign;
    refused_starts += core.stops().fault_cause() == kWriterConflict;
    return std::max(call, 1LL);
  }

  robots::ParallelRobot robot_;
  int n_, m_;
  double dt_;
  std::mt19937_64 rng_;
};

class SupervisorCoreFuzz : public ::testing::TestWithParam<std::string_view> {};

TEST_P(SupervisorCoreFuzz, EveryCommandIsWithinEveryLimitAndStopsLatch) {
  const std::uint64_t seed = env_or("PKM_FUZZ_SEED", 20260517);
  const long long steps = static_cast<long long>(env_or("PKM_FUZZ_STEPS", 1'000'000));
  CoreFuzzer fuzz(GetParam(), seed);
  fuzz.run(steps);
  const auto& c = fuzz.checked;
  EXPECT_EQ(c.violations, 0) << "first: " << c.first_violation << " (seed " << seed << ")";
  EXPECT_EQ(fuzz.allocations, 0) << "the real-time calls allocated";
  // The run reached what it is meant to exercise.
  EXPECT_GT(fuzz.cores, 10);
  EXPECT_GT(fuzz.stops, 10);
  EXPECT_GT(fuzz.resets, 10);
  EXPECT_GT(fuzz.resumed, 10) << "resets that reached their resume cycle";
  EXPECT_GT(fuzz.holds, 0);
  EXPECT_GT(fuzz.late_forwarded, 20) << "late efforts forwarded for their own state";
  EXPECT_GT(fuzz.failovers, 0) << "automatic take-overs by a standby (3–12 per run seen)";
  EXPECT_GT(fuzz.foreign, 100) << "intruders' efforts refused";
  std::printf(
      "%s: %lld calls, %lld cores, %lld stops, %lld holds, %lld resets, %lld resumed, %lld late "
      "forwarded, %lld failovers, %lld intruders' efforts refused, %lld cores ended by a writer "
      "conflict; outputs digest %016llx\n",
      std::string(GetParam()).c_str(), fuzz.performed, fuzz.cores, fuzz.stops, fuzz.holds,
      fuzz.resets, fuzz.resumed, fuzz.late_forwarded, fuzz.failovers, fuzz.foreign,
      fuzz.refused_starts, static_cast<unsigned long long>(c.digest));
}

INSTANTIATE_TEST_SUITE_P(Robots, SupervisorCoreFuzz,
                         ::testing::Values("delta", "veloce", "dual_v", "arrow"),
                         [](const auto& test) { return std::string(test.param); });

}  // namespace
}  // namespace pkm::supervisor
