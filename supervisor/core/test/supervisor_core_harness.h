#pragma once
// What the SupervisorCore tests and the fuzz share: a Delta at rest at home, its states and
// efforts as the plant and a controller send them, and outputs kept in vectors.
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pkm/robots/catalogue.h"
#include "pkm/supervisor/supervisor_core.h"

namespace pkm::supervisor::testing {

inline constexpr std::uint64_t kRobotId = 7;

struct Recorded : SupervisorOutputs {
  std::vector<msg::Command> commands;
  std::vector<msg::Rejection> rejections;
  std::vector<SupervisorEvent> events;
  std::vector<std::string> modes;  // the `why` of each mode change
  std::vector<msg::Resume> resumes;
  void command(const msg::Command& c) override { commands.push_back(c); }
  void rejection(const msg::Rejection& r) override { rejections.push_back(r); }
  void event(const SupervisorEvent& e) override { events.push_back(e); }
  void mode_changed(std::string_view why) override { modes.emplace_back(why); }
  void note(std::string_view) override {}
  void resume(const msg::Resume& r) override { resumes.push_back(r); }
  std::vector<msg::ActiveController> actives;
  void active(const msg::ActiveController& a) override { actives.push_back(a); }
  /// The segment a well-behaved controller answers state k on (the newest resume it drives).
  std::uint32_t segment_at(long long k) const {
    std::uint32_t s = 0;
    for (const auto& r : resumes)
      if (static_cast<long long>(r.resume_seq()) <= k) s = r.segment();
    return s;
  }
  /// The first event of `reason` (and, if given, of stop category `stop`), or null.
  const SupervisorEvent* first(msg::EventReason reason,
                               std::optional<msg::StopCategory> stop = std::nullopt) const {
    for (const auto& e : events)
      if (e.reason == reason && (!stop || e.stop == *stop)) return &e;
    return nullptr;
  }
  /// Prose, for what only the text tells (a person's reading of the event).
  bool has_event(std::string_view text) const {
    for (const auto& e : events)
      if (std::string_view(e.text.data()).find(text) != std::string_view::npos) return true;
    return false;
  }
  std::string events_text() const {  // every event's text, for a failure message
    std::string all;
    for (const auto& e : events) all += std::string(e.text.data()) + "\n";
    return all;
  }
  long long rejections_of(std::string_view check) const {
    long long c = 0;
    for (const auto& r : rejections) c += check == r.check().c_str();
    return c;
  }
};

/// A Delta cell (or another robot of the catalogue) in lockstep (or realtime) with controller "a"
/// (active); tests with a standby add "b" to config.controllers (in lockstep every controller of
/// the graph is waited for).
struct CoreRig {
  explicit CoreRig(bool realtime = false, double handover_s = 0.0,
                   std::string_view robot_name = "delta")
      : robot(robots::make_robot(robot_name)),
        n(robot.num_actuators()),
        home(robot.home_pose()),
        q_home(robot.inverse_geometry(home)) {
    config.limits = default_limits(robot);
    config.stop1.category = 1;
    config.stop2.category = 2;
    config.dt = 1.0 / robot.description().control_rate_hz;
    config.samples = 100000;
    config.robot_id = kRobotId;
    config.realtime = realtime;
    config.deadline_cycles = 5;
    config.swap_handover_s = handover_s;
    config.controllers = {"a"};
    config.active = "a";
  }
  SupervisorCore& make() {
    core.emplace(robot, config, out);
    return *core;
  }
  msg::JointState state(long long k, std::uint32_t flags = msg::STATE_FLAG_TORQUE_ON) const {
    msg::JointState s;
    s.seq(static_cast<std::uint64_t>(k));
    s.robot_id(kRobotId);
    s.actuator_count(static_cast<std::uint16_t>(n));
    s.pose_count(static_cast<std::uint16_t>(home.size()));
    s.stamp_ns(now(k));
    s.sim_time_s(static_cast<double>(k) * config.dt);
    s.flags(flags);
    for (int i = 0; i < n; ++i) s.q()[i] = q_home[i];
    for (int i = 0; i < home.size(); ++i) s.x()[i] = home[i];
    return s;
  }
  msg::Effort effort(const char* id, long long k, double tau) const {
    msg::Effort e;
    e.controller_id(id);
    e.seq(static_cast<std::uint64_t>(k));
    e.ready(true);
    e.robot_id(kRobotId);
    e.actuator_count(static_cast<std::uint16_t>(n));
    e.stamp_ns(now(k));
    for (int i = 0; i < n; ++i) e.tau()[i] = tau;
    e.segment(out.segment_at(k));
    return e;
  }
  std::int64_t now(long long k) const {
    return 1'000'000'000 + static_cast<std::int64_t>(static_cast<double>(k) * config.dt * 1e9);
  }
  SupervisorLink link(long long k) const { return {now(k), 1, 0, 0}; }
  /// One lockstep cycle: state k, the active controller's answer, the step.
  void cycle(long long k, double tau, const char* id = "a") {
    core->on_state(state(k), now(k));
    core->on_effort(effort(id, k, tau), now(k));
    core->step(link(k));
  }
  const msg::Command& last() const { return out.commands.back(); }

  robots::ParallelRobot robot;
  int n;
  PoseVector home;
  JointVector q_home;
  SupervisorConfig config;
  Recorded out;
  std::optional<SupervisorCore> core;
};

}  // namespace pkm::supervisor::testing
