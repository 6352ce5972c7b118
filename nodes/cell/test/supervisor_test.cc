// The safety supervisor proven by fault injection, through the real processes: a controller
// injects a fault (graph: node.inject) or is killed / frozen, or the supervisor is killed; each
// must produce the configured reaction within the configured number of cycles, the recorded
// reason (the logger's MCAP), and — checked on the plant's own record — no commanded or applied
// effort outside the limits at any cycle.
#include <algorithm>
#include <cmath>
#include <optional>

#include <gtest/gtest.h>

#include <pkm/msg/pkm_msgs.h>

#include "cell_harness.h"
#include "pkm/recording/mcap.h"
#include "pkm/robots/catalogue.h"
#include "pkm/runtime/message_traits.h"
#include "pkm/supervisor/controlled_stop.h"

namespace {

using namespace pkm::cell::testing;
namespace msg = pkm::msg;

constexpr int kTorqueOff = 2;  // msg::MODE_TORQUE_OFF in the record's mode column

std::vector<msg::Event> recorded_events(const std::string& mcap) {
  std::vector<msg::Event> out;
  const auto c = pkm::recording::read_mcap(mcap);
  for (const auto& m : c.messages) {
    if (!c.channels.at(m.channel_id).topic.ends_with("events")) continue;
    msg::Event e;
    if (pkm::runtime::deserialize(m.data.data(), m.data.size(), e)) out.push_back(e);
  }
  return out;
}

std::optional<msg::Event> find_event(const std::vector<msg::Event>& events,
                                     msg::EventReason reason) {
  for (const auto& e : events)
    if (e.reason() == reason) return e;
  return std::nullopt;
}

std::string describe(const std::vector<msg::Event>& events) {
  std::string s;
  for (const auto& e : events)
    s += std::string(e.node().c_str()) + " cycle " + std::to_string(e.cycle()) + " seq " +
         std::to_string(e.seq()) + ": " + e.text().c_str() + "\n";
  return s;
}

// The nodes of one graph, each a real process; the controller node's `inject` text, if any.
struct Cell {
  std::string dir, graph, scenario;
  pkm::robots::ParallelRobot robot;
  int n, m;
  double dt;
  std::vector<Process> nodes;
  std::optional<Process> controller;

  Cell(const std::string& name, const std::string& scenario_file, const std::string& extra,
       const std::string& inject = {}, int slot = 0)
      : dir(test_dir(name)),
        scenario(scenario_file),
        robot(pkm::robots::make_robot(robot_of(scenario_file))),
        n(robot.num_actuators()),
        m(robot.num_dof()),
        dt(0) {
    const std::string nodes_text =
        "node { name: \"trajectory\" kind: TRAJECTORY }\n"
        "node { name: \"controller\" kind: CONTROLLER " +
        (inject.empty() ? std::string() : "inject { " + inject + " }") +
        " }\n"
        "node { name: \"supervisor\" kind: SUPERVISOR }\n"
        "node { name: \"logger\" kind: LOGGER }\n"
        "node { name: \"plant_server\" kind: PLANT_SERVER }\n";
    graph = write_graph(dir, scenario_file, private_domain(slot), name + "/", nodes_text + extra);
  }
  static std::string robot_of(const std::string& scenario_file) {
    const std::string text = read_text(scenario_file);
    const auto at = text.find("robot: \"") + 8;
    return text.substr(at, text.find('"', at) - at);
  }
  std::string node(const std::string& program, const std::string& extra = {}) const {
    return kBin + "/" + program + " --graph " + graph + " --node " + program + extra;
  }
  void start() {
    controller.emplace(node("controller"), dir + "/controller.log");
    for (const char* p : {"trajectory", "supervisor"})
      nodes.emplace_back(node(p), dir + "/" + p + ".log");
    nodes.emplace_back(node("logger", " --record " + dir + "/run.mcap"), dir + "/logger.log");
    nodes.emplace_back(node("plant_server", " --record " + dir + "/plant.csv"),
                       dir + "/plant_server.log");
  }
  /// Waits for the plant (at most `timeout_s`), then the others; kills whatever is left.
  int finish(double timeout_s) {
    auto& plant = nodes.back();
    const auto until = std::chrono::steady_clock::now() +
                       std::chrono::milliseconds(static_cast<int>(timeout_s * 1e3));
    int status = -1;
    while (std::chrono::steady_clock::now() < until) {
      int s = 0;
      if (waitpid(plant.pid, &s, WNOHANG) == plant.pid) {
        status = WIFEXITED(s) ? WEXITSTATUS(s) : 128 + WTERMSIG(s);
        plant.status = status;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // the others end with it
    for (auto* p : all()) {
      p->signal(SIGCONT);
      int s = 0;
      if (waitpid(p->pid, &s, WNOHANG) != p->pid) {
        kill(-p->pid, SIGKILL);
        p->wait();
      }
    }
    return status;
  }
  std::vector<Process*> all() {
    std::vector<Process*> v;
    for (auto& p : nodes) v.push_back(&p);
    if (controller) v.push_back(&*controller);
    return v;
  }
  std::vector<Row> rows() const { return read_record(dir + "/plant.csv", n, m); }
  std::vector<msg::Event> events() const { return recorded_events(dir + "/run.mcap"); }
  std::string logs() const {
    return "supervisor:\n" + read_text(dir + "/supervisor.log") + "plant:\n" +
           read_text(dir + "/plant_server.log");
  }
};

// No commanded and no applied effort beyond `limit` at any cycle.
void expect_within(const std::vector<Row>& rows, const pkm::JointVector& limit) {
  double worst = 0;
  for (const auto& r : rows)
    for (int i = 0; i < limit.size(); ++i) {
      worst = std::max(worst, std::abs(r.commanded[i]) / limit[i]);
      worst = std::max(worst, std::abs(r.applied[i]) / limit[i]);
      ASSERT_TRUE(std::isfinite(r.commanded[i])) << "cycle " << r.k;
    }
  std::printf("[figure] largest commanded/applied effort: %.3f of the limit\n", worst);
  EXPECT_LE(worst, 1.0 + 1e-12);
}

// Platform speed from the record's poses (translation axes), m/s.
double speed(const std::vector<Row>& rows, std::size_t k, double dt, int axes) {
  double s = 0;
  for (int a = 0; a < axes; ++a) s += std::pow((rows[k].X[a] - rows[k - 1].X[a]) / dt, 2);
  return std::sqrt(s);
}

// The first cycle ≥ from with a torque-off command, or rows.size().
std::size_t first_torque_off(const std::vector<Row>& rows, std::size_t from) {
  for (std::size_t k = from; k < rows.size(); ++k)
    if (rows[k].mode == kTorqueOff) return k;
  return rows.size();
}

const pkm::JointVector& limits_of(const Cell& c) {
  static pkm::JointVector l;
  l = c.robot.effort_limits();
  return l;
}

constexpr int kAt = 838;  // the cycle faults are injected at: the Delta at full speed (1.18 m/s)

TEST(Supervisor, EffortTwiceTheLimitTripsACategory1StopToStandstill) {
  Cell cell("sup_effort2x", kData + "/small_delta_rt.pbtxt",
            "supervisor { effort_action: TRIP reaction { check: \"effort_limit\" stop: STOP_CAT1 } "
            "}",
            "kind: EFFORT_SCALE at_cycle: " + std::to_string(kAt) + " cycles: 100000 value: 2", 1);
  cell.start();
  cell.finish(60);
  const auto rows = cell.rows();
  const auto events = cell.events();
  ASSERT_GT(rows.size(), kAt + 200u) << cell.logs();
  const auto e = find_event(events, msg::REASON_EFFORT_LIMIT);
  ASSERT_TRUE(e) << describe(events) << cell.logs();
  EXPECT_EQ(e->seq(), static_cast<unsigned>(kAt));  // the very cycle
  EXPECT_EQ(e->stop(), msg::STOP_CAT1);
  EXPECT_NEAR(std::abs(e->value()), 2 * e->limit(), 1e-9 * e->limit());
  expect_within(rows, limits_of(cell));
  // Category 1: a controlled stop to standstill (as predicted from the speed at the trip), then
  // torque off.
  const double dt = 1.0 / 500;
  pkm::Xyza v0 = pkm::Xyza::Zero();
  for (int a = 0; a < 3; ++a) v0[a] = (rows[kAt].X[a] - rows[kAt - 1].X[a]) / dt;
  const pkm::supervisor::StopProfile profile(pkm::Xyza::Zero(), v0, pkm::Xyza::Zero(),
                                             pkm::supervisor::StopConfig{}.limits());
  const std::size_t off = first_torque_off(rows, kAt);
  ASSERT_LT(off, rows.size()) << "no torque off after the stop\n" << describe(events);
  const double stop_s = (off - kAt) * dt;
  double distance = 0;
  for (std::size_t k = kAt; k <= off; ++k) {
    double d = 0;
    for (int a = 0; a < 3; ++a) d += std::pow(rows[k].X[a] - rows[kAt].X[a], 2);
    distance = std::max(distance, std::sqrt(d));
  }
  std::printf(
      "[figure] category 1 from %.3f m/s: stopped in %.3f s (predicted %.3f s + window), "
      "%.1f mm (predicted %.1f mm)\n",
      v0.norm(), stop_s, profile.stopping_time_s(), 1e3 * distance,
      1e3 * profile.stopping_distance_m());
  // + the standstill confirmation window (50 cycles) and a margin
  EXPECT_LE(stop_s, profile.stopping_time_s() + 50 * dt + 0.1);
  EXPECT_LE(distance, profile.stopping_distance_m() + 0.005);
  EXPECT_LT(speed(rows, off, dt, 3), 0.02);
  for (std::size_t k = off; k < rows.size(); ++k) ASSERT_EQ(rows[k].mode, kTorqueOff) << k;
  EXPECT_TRUE(find_event(events, msg::REASON_NONE)) << describe(events);  // "standstill"
}

TEST(Supervisor, NanEffortIsRejectedAndTorqueIsOffAtOnce) {
  Cell cell("sup_nan", kData + "/small_delta_rt.pbtxt", "",
            "kind: NAN_EFFORT at_cycle: " + std::to_string(kAt) + " cycles: 1", 2);
  cell.start();
  cell.finish(60);
  const auto rows = cell.rows();
  const auto events = cell.events();
  ASSERT_GT(rows.size(), kAt + 10u) << cell.logs();
  const auto e = find_event(events, msg::REASON_NON_FINITE);
  ASSERT_TRUE(e) << describe(events);
  EXPECT_EQ(e->stop(), msg::STOP_CAT0);
  EXPECT_EQ(e->seq(), static_cast<unsigned>(kAt));
  EXPECT_EQ(first_torque_off(rows, 0), static_cast<std::size_t>(kAt));  // that very cycle
  for (std::size_t k = kAt; k < rows.size(); ++k) ASSERT_EQ(rows[k].mode, kTorqueOff) << k;
  expect_within(rows, limits_of(cell));
}

TEST(Supervisor, AnEffortBeyondTheLimitIsSaturatedWhenConfiguredSo) {
  Cell cell("sup_saturate", kData + "/small_delta_rt.pbtxt", "",
            "kind: EFFORT_SCALE at_cycle: " + std::to_string(kAt) + " cycles: 20 value: 2", 3);
  cell.start();
  EXPECT_EQ(cell.finish(60), 0) << cell.logs();
  const auto rows = cell.rows();
  const auto& limit = limits_of(cell);
  ASSERT_EQ(rows.size(), 3001u);
  for (int k = kAt; k < kAt + 20; ++k)
    for (int i = 0; i < cell.n; ++i) EXPECT_DOUBLE_EQ(std::abs(rows[k].commanded[i]), limit[i]);
  for (const auto& r : rows) ASSERT_EQ(r.mode, 0) << "cycle " << r.k;  // no stop
  const auto e = find_event(cell.events(), msg::REASON_EFFORT_LIMIT);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->stop(), msg::STOP_NONE);
  expect_within(rows, limit);
}

TEST(Supervisor, AnEffortForAnOldStateIsRejectedAndRecorded) {
  Cell cell("sup_seq", kData + "/small_delta_rt.pbtxt", "",
            "kind: OLD_SEQ at_cycle: " + std::to_string(kAt) + " cycles: 1 value: 3", 4);
  cell.start();
  EXPECT_EQ(cell.finish(60), 0) << cell.logs();
  const auto rows = cell.rows();
  ASSERT_EQ(rows.size(), 3001u);
  const auto events = cell.events();
  const auto e = find_event(events, msg::REASON_STALE_SEQ);
  ASSERT_TRUE(e) << describe(events);
  EXPECT_EQ(e->value(), kAt - 3);  // the seq it claimed
  EXPECT_EQ(e->stop(), msg::STOP_NONE);
  for (const auto& r : rows) ASSERT_EQ(r.mode, 0) << "cycle " << r.k;
}

// ‖(I − R)Γ‖ of every commanded effort at its cycle's pose.
double worst_internal_force(const Cell& cell, const std::vector<Row>& rows) {
  double worst = 0;
  pkm::JointMatrix R;
  for (const auto& r : rows) {
    pkm::PoseVector X(cell.m);
    for (int a = 0; a < cell.m; ++a) X[a] = r.X[a];
    const auto k = cell.robot.kinematics_from_pose(X, pkm::PoseVector::Zero(cell.m));
    cell.robot.internal_force_projector(k, R);
    pkm::JointVector tau(cell.n);
    for (int i = 0; i < cell.n; ++i) tau[i] = r.commanded[i];
    worst = std::max(worst, (tau - R * tau).norm());
  }
  return worst;
}

void expect_internal_force_trip(const std::string& scenario, double bound, int slot) {
  char extra[256];
  std::snprintf(extra, sizeof extra,
                "supervisor { internal_force_norm_max: %g reaction { check: \"internal_force\" "
                "stop: STOP_CAT1 } }",
                bound);
  Cell cell("sup_internal_" + std::to_string(slot), scenario, extra,
            "kind: INTERNAL_FORCE at_cycle: " + std::to_string(kAt) +
                " cycles: 5 value: " + std::to_string(10 * bound),
            slot);
  cell.start();
  cell.finish(90);
  const auto rows = cell.rows();
  const auto events = cell.events();
  ASSERT_GT(rows.size(), kAt + 100u) << cell.logs();
  const auto e = find_event(events, msg::REASON_INTERNAL_FORCE);
  ASSERT_TRUE(e) << describe(events) << cell.logs();
  EXPECT_EQ(e->seq(), static_cast<unsigned>(kAt));
  EXPECT_EQ(e->stop(), msg::STOP_CAT1);
  EXPECT_NEAR(e->value(), 10 * bound, 0.05 * bound);  // the spike, measured by the supervisor
  const double worst = worst_internal_force(cell, rows);
  std::printf("[figure] %s: largest ‖(I − R)Γ‖ commanded %.3g (bound %g)\n",
              cell.robot.name().c_str(), worst, bound);
  EXPECT_LE(worst, bound);
  expect_within(rows, limits_of(cell));
  EXPECT_LT(first_torque_off(rows, kAt), rows.size()) << describe(events);
}

TEST(Supervisor, InternalForceSpikeOnDualVTrips) {
  expect_internal_force_trip(kData + "/small_dual_v_ct.pbtxt", 0.5, 5);
}

TEST(Supervisor, InternalForceSpikeOnArrowTrips) {
  expect_internal_force_trip(kData + "/small_arrow.pbtxt", 20.0, 6);
}

}  // namespace

namespace {

// pkmctl as an operator would use it; its exit status in `status`.
std::string pkmctl(const std::string& args, int* status = nullptr) {
  std::string out;
  FILE* pipe = popen((std::string(PKMCTL) + " " + args + " 2>&1").c_str(), "r");
  char buf[512];
  while (pipe && fgets(buf, sizeof buf, pipe)) out += buf;
  const int s = pipe ? pclose(pipe) : -1;
  if (status) *status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  return out;
}

// Polls `pkmctl status` until the supervisor reports `state` (or `timeout_s` passes).
bool wait_for_supervisor(const Cell& cell, const std::string& state, double timeout_s) {
  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::milliseconds(static_cast<int>(timeout_s * 1e3));
  while (std::chrono::steady_clock::now() < until) {
    const std::string out = pkmctl("status --json --graph " + cell.graph);
    if (out.find("\"node\": \"supervisor\", \"state\": \"" + state + "\"") != std::string::npos)
      return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

std::optional<msg::Event> find_event_text(const std::vector<msg::Event>& events,
                                          const std::string& text) {
  for (const auto& e : events)
    if (std::string(e.text().c_str()).find(text) != std::string::npos) return e;
  return std::nullopt;
}

TEST(Supervisor, LeavingTheWorkspaceStopsAndAResetIsRefusedWhileOutside) {
  Cell cell("sup_workspace", kData + "/small_delta_long.pbtxt",
            "supervisor { workspace { box_min: [-0.3, -0.3, -0.6] box_max: [0.03, 0.3, -0.2] } "
            "reaction { check: \"workspace\" stop: STOP_CAT1 } }",
            "", 7);
  cell.start();
  ASSERT_TRUE(wait_for_supervisor(cell, "fault", 20)) << cell.logs();
  int status = -1;
  const std::string refused = pkmctl("reset --graph " + cell.graph, &status);
  EXPECT_EQ(status, 1) << refused;
  EXPECT_NE(refused.find("cause persists: workspace"), std::string::npos) << refused;
  cell.finish(60);
  const auto rows = cell.rows();
  const auto events = cell.events();
  std::size_t outside = 0;
  while (outside < rows.size() && rows[outside].X[0] <= 0.03) ++outside;
  ASSERT_LT(outside, rows.size());
  const auto e = find_event(events, msg::REASON_WORKSPACE_LIMIT);
  ASSERT_TRUE(e) << describe(events);
  EXPECT_EQ(e->seq(), outside);  // the first cycle outside the box
  EXPECT_EQ(e->stop(), msg::STOP_CAT1);
  EXPECT_NEAR(e->value(), rows[outside].X[0], 1e-12);
  EXPECT_EQ(e->limit(), 0.03);
  EXPECT_LT(first_torque_off(rows, outside), outside + 250) << describe(events);  // ≤ 0.5 s
  expect_within(rows, limits_of(cell));
}

TEST(Supervisor, OperatorCategory2StopHoldsThePoseUntilReset) {
  Cell cell("sup_operator", kData + "/small_delta_long.pbtxt", "", "", 8);
  cell.start();
  ASSERT_TRUE(wait_for_supervisor(cell, "running", 20)) << cell.logs();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  int status = -1;
  const std::string stop = pkmctl("stop --category 2 --graph " + cell.graph, &status);
  EXPECT_EQ(status, 0) << stop;
  EXPECT_NE(stop.find("category 2 stop"), std::string::npos) << stop;
  EXPECT_TRUE(wait_for_supervisor(cell, "holding", 10)) << cell.logs();
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  const std::string reset = pkmctl("reset --graph " + cell.graph, &status);
  EXPECT_EQ(status, 0) << reset;
  EXPECT_NE(reset.find("running"), std::string::npos) << reset;
  EXPECT_EQ(cell.finish(60), 0) << cell.logs();
  const auto rows = cell.rows();
  const auto events = cell.events();
  const auto held = find_event_text(events, ": holding");
  const auto back = find_event_text(events, "reset by");
  ASSERT_TRUE(held && back) << describe(events);
  ASSERT_LT(held->seq(), back->seq());
  double drift = 0;
  for (auto k = held->seq(); k < back->seq(); ++k) {
    double d = 0;
    for (int a = 0; a < 3; ++a) d += std::pow(rows[k].X[a] - rows[held->seq()].X[a], 2);
    drift = std::max(drift, std::sqrt(d));
  }
  std::printf("[figure] category 2: held %llu cycles, drift %.3f mm\n",
              static_cast<unsigned long long>(back->seq() - held->seq()), 1e3 * drift);
  EXPECT_GT(back->seq() - held->seq(), 50u);
  EXPECT_LT(drift, 0.5e-3);
  for (const auto& r : rows) ASSERT_EQ(r.mode, 0) << "cycle " << r.k;  // never torque off
  expect_within(rows, limits_of(cell));
}

// The last state seq the controller answered, from the recording.
long long last_effort_seq(const std::string& mcap) {
  long long last = -1;
  const auto c = pkm::recording::read_mcap(mcap);
  for (const auto& m : c.messages) {
    if (!c.channels.at(m.channel_id).topic.ends_with("effort")) continue;
    msg::Effort e;
    if (pkm::runtime::deserialize(m.data.data(), m.data.size(), e))
      last = std::max(last, static_cast<long long>(e.seq()));
  }
  return last;
}

// Realtime at 500 Hz; the watchdogs' periods in cycles.
constexpr int kDeadlineCycles = 25, kHoldCycles = 50;
const std::string kRealtime =
    "mode: REALTIME supervisor { effort_deadline_cycles: " + std::to_string(kDeadlineCycles) +
    " } plant { hold_cycles: " + std::to_string(kHoldCycles) + " }";

void expect_controller_loss_stops_the_robot(int signal, int slot) {
  Cell cell("sup_rt_" + std::to_string(signal), kData + "/small_delta_rt.pbtxt", kRealtime, "",
            slot);
  cell.start();
  ASSERT_TRUE(wait_for_supervisor(cell, "running", 20)) << cell.logs();
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  cell.controller->signal(signal);
  cell.finish(30);
  const auto rows = cell.rows();
  const auto events = cell.events();
  const long long last = last_effort_seq(cell.dir + "/run.mcap");
  ASSERT_GT(last, 500) << describe(events);
  const auto lost = find_event_text(events, "lost");
  ASSERT_TRUE(lost) << describe(events) << cell.logs();
  EXPECT_STREQ(lost->node().c_str(), "supervisor");
  EXPECT_EQ(lost->stop(), msg::STOP_CAT1);
  std::printf("[figure] controller %s after cycle %lld: supervisor reacted at cycle %llu\n",
              signal == SIGKILL ? "killed" : "frozen", last,
              static_cast<unsigned long long>(lost->seq()));
  EXPECT_GE(static_cast<long long>(lost->seq()), last);
  EXPECT_LE(static_cast<long long>(lost->seq()), last + kDeadlineCycles + 10);
  // A controlled stop from the supervisor, then torque off; the plant kept getting commands.
  const std::size_t off = first_torque_off(rows, static_cast<std::size_t>(lost->seq()));
  ASSERT_LT(off, rows.size()) << describe(events);
  EXPECT_LT(off, lost->seq() + 250);
  expect_within(rows, limits_of(cell));
}

TEST(Supervisor, RealtimeKilledControllerLeadsToAControlledStop) {
  expect_controller_loss_stops_the_robot(SIGKILL, 9);
}

TEST(Supervisor, RealtimeFrozenControllerLeadsToAControlledStop) {
  expect_controller_loss_stops_the_robot(SIGSTOP, 10);
}

TEST(Supervisor, RealtimeKilledSupervisorMakesThePlantRemoveTorque) {
  Cell cell("sup_rt_kill_sup", kData + "/small_delta_rt.pbtxt", kRealtime, "", 11);
  cell.start();
  ASSERT_TRUE(wait_for_supervisor(cell, "running", 20)) << cell.logs();
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  cell.nodes[1].signal(SIGKILL);  // trajectory, supervisor, logger, plant_server
  cell.finish(30);
  const auto rows = cell.rows();
  std::size_t last_fresh = 0;
  for (std::size_t k = 0; k < rows.size(); ++k)
    if (rows[k].fresh && rows[k].mode >= 0) last_fresh = k;
  ASSERT_GT(last_fresh, 500u) << cell.logs();
  ASSERT_GT(rows.size(), last_fresh + kHoldCycles + 20) << cell.logs();
  std::size_t zero_from = rows.size();
  for (std::size_t k = last_fresh + 1; k < rows.size() && zero_from == rows.size(); ++k)
    if (std::all_of(rows[k].applied.begin(), rows[k].applied.end(),
                    [](double x) { return x == 0.0; }))
      zero_from = k;
  std::printf("[figure] supervisor killed after cycle %zu: torque off %zu cycles later\n",
              last_fresh, zero_from - last_fresh);
  // hold_cycles held, the deciding cycle and the drives' one-sample delay, at most
  EXPECT_LE(zero_from - last_fresh, static_cast<std::size_t>(kHoldCycles + 2));
  for (std::size_t k = zero_from; k < rows.size(); ++k)
    for (double x : rows[k].applied) ASSERT_EQ(x, 0.0) << "torque back at cycle " << k;
  const std::string plant_log = read_text(cell.dir + "/plant_server.log");
  EXPECT_TRUE(plant_log.find("supervisor lost") != std::string::npos ||
              plant_log.find("drive-side watchdog") != std::string::npos)
      << plant_log;
}

}  // namespace
