// A report from a recording alone: a recording written here the way the logger writes one (its
// metadata, the DDS type support's CDR bytes, the IDL as schema) reads back per cycle — poses as
// offsets from home against the reference, the command and its box, the driving law's estimates,
// the stop and the reset on the time axis, the plant's result — and its page embeds every figure
// gnuplot drew.
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include <pkm/msg/pkm_msgs.h>

#include "pkm/recording/idl_text.h"
#include "pkm/recording/mcap.h"
#include "pkm/recording/run_metadata.h"
#include "pkm/report/report.h"
#include "pkm/robots/catalogue.h"
#include "pkm/runtime/message_traits.h"

namespace {

using namespace pkm;
using pkm::JointMatrix;
using pkm::JointVector;
using pkm::PoseVector;
constexpr double kHomeZ = -0.3;

class Recording {
 public:
  explicit Recording(const std::filesystem::path& path) : w_(path, "pkm-cell", "report_test") {
    recording::RunMetadata m;
    m.robot = "delta";
    m.axes = {"x", "y", "z"};
    m.home = {0, 0, kHomeZ};
    m.actuator_kinds = {"rotary", "rotary", "rotary"};
    m.rate_hz = 1000;
    m.mode = "lockstep";
    w_.add_metadata(recording::kRunMetadataName, m.to_map());
  }
  template <class Msg>
  void write(const std::string& topic, const Msg& m) {
    if (!channels_.count(topic)) {
      const auto schema =
          w_.add_schema(runtime::type_name<Msg>(), "omgidl", recording::message_idl());
      channels_[topic] = w_.add_channel(schema, "cell/delta/" + topic, "cdr");
    }
    std::vector<std::uint8_t> bytes;
    ASSERT_TRUE(runtime::serialize(m, bytes));
    ++time_;
    w_.write_message(channels_[topic], 0, time_, time_, bytes.data(), bytes.size());
  }
  void finish() { w_.finish(); }

 private:
  recording::McapWriter w_;
  std::map<std::string, std::uint16_t> channels_;
  std::uint64_t time_ = 0;
};

msg::Event event(std::uint64_t seq, msg::EventReason reason, msg::StopCategory stop) {
  msg::Event e;
  e.node("supervisor");
  e.seq(seq);
  e.reason(reason);
  e.stop(stop);
  e.text("what happened");
  return e;
}

// 1 000 cycles of a Delta at 1 kHz: x = 1 mm below its reference; a category-1 stop at 500 and
// a reset at 700; the law's two estimates ramp.
void write_run(const std::filesystem::path& path) {
  Recording r(path);
  msg::ActiveController active;
  active.controller_id("arise");
  r.write("active", active);
  for (std::uint64_t k = 0; k < 1000; k += msg::MAX_SETPOINT_BATCH) {
    msg::SetpointBatch b;
    b.count(msg::MAX_SETPOINT_BATCH);
    for (std::uint32_t i = 0; i < b.count(); ++i) {
      auto& sp = b.samples()[i];
      sp.index(k + i);
      sp.actuator_count(3);
      sp.pose_count(4);
      sp.xd()[2] = 0.01;  // 10 mm above home
      sp.qd()[0] = 0.1;
    }
    r.write("setpoint", b);
  }
  for (std::uint64_t k = 0; k < 1000; ++k) {
    msg::JointState s;
    s.seq(k);
    s.sim_time_s(k * 1e-3);
    s.actuator_count(3);
    s.pose_count(3);
    s.x()[2] = kHomeZ + 0.009;    // 1 mm below the reference
    s.q()[0] = 0.1 - M_PI / 180;  // 1° behind
    s.flags(k % 100 == 0 ? msg::STATE_FLAG_COMMAND_HELD : 0);
    r.write("state", s);
    msg::Effort e;
    e.controller_id("arise");
    e.seq(k);
    e.estimate_count(2);
    e.estimates()[0] = 1e-3 * k;
    e.estimates()[1] = -1;
    r.write("effort", e);
    msg::Command c;
    c.seq(k);
    c.actuator_count(3);
    c.tau()[1] = 2.5;
    c.tau_min()[1] = -10;
    c.tau_max()[1] = 10;
    r.write("command", c);
  }
  r.write("events", event(500, msg::REASON_EFFORT_LIMIT, msg::STOP_CAT1));
  r.write("events", event(700, msg::REASON_RESET, msg::STOP_NONE));
  msg::RunResult result;
  result.samples(1000);
  result.rmse_translation_mm(1.0000000000000002);
  result.missed_commands(10);
  r.write("result", result);
  r.finish();
}

TEST(Report, ARecordingReadsBackPerCycleWithItsEventsAndResult) {
  const auto path = std::filesystem::path(::testing::TempDir()) / "report_run.mcap";
  write_run(path);
  const auto run = report::load_run(path);
  EXPECT_EQ(run.label, "report_run");
  ASSERT_TRUE(run.meta);
  EXPECT_EQ(run.meta->robot, "delta");
  EXPECT_EQ(run.actuators, 3);
  ASSERT_EQ(run.t.size(), 1000u);
  EXPECT_DOUBLE_EQ(run.t[250], 0.25);
  EXPECT_NEAR(run.x[250][2], 0.009, 1e-12);  // an offset from home
  EXPECT_TRUE(std::isnan(run.x[250][3]));    // a Delta has no α
  EXPECT_DOUBLE_EQ(run.xd[250][2], 0.01);
  EXPECT_NEAR(run.qd[250][0] - run.q[250][0], M_PI / 180, 1e-12);
  EXPECT_DOUBLE_EQ(run.tau[250][1], 2.5);
  EXPECT_DOUBLE_EQ(run.tau_max[250][1], 10);
  EXPECT_EQ(std::count(run.held.begin(), run.held.end(), 1), 10);
  ASSERT_EQ(run.estimates.size(), 1000u);
  EXPECT_DOUBLE_EQ(run.estimates[400][0], 0.4);
  ASSERT_EQ(run.marks.size(), 2u);
  EXPECT_EQ(run.marks[0].kind, "stop");
  EXPECT_EQ(run.marks[0].stop_category, 1);
  EXPECT_EQ(run.marks[0].reason, "EFFORT_LIMIT");
  EXPECT_DOUBLE_EQ(run.marks[0].t, 0.5);
  EXPECT_EQ(run.marks[1].kind, "reset");
  ASSERT_TRUE(run.result);
  EXPECT_EQ(run.result->rmse_translation_mm, 1.0000000000000002);
  EXPECT_EQ(run.result->missed_commands, 10);
}

TEST(Report, ThePageEmbedsEveryFigureAndThePlantsCriteria) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / "report_page";
  const auto file = std::filesystem::path(::testing::TempDir()) / "report_page_run.mcap";
  write_run(file);
  const auto page = report::write_report({report::load_run(file)}, dir);
  std::ifstream in(page);
  const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* id :
       {"task_error", "task_pose", "joint_error", "efforts", "estimates", "timeline"}) {
    EXPECT_NE(html.find(std::string("<h2 id=\"") + id + "\">"), std::string::npos) << id;
    EXPECT_GT(std::filesystem::file_size(dir / "figures" / (std::string(id) + ".png")), 5000u)
        << id;
  }
  int images = 0;  // each a base64 PNG of some size (std::regex overflows its stack on these)
  const std::string tag = "src=\"data:image/png;base64,";
  for (auto at = html.find(tag); at != std::string::npos; at = html.find(tag, at + 1)) {
    const auto start = at + tag.size(), end = html.find('"', start);
    images +=
        end != std::string::npos && end - start > 1000 &&
        html.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/=",
                               start) == end;
  }
  EXPECT_EQ(images, 6);
  EXPECT_NE(html.find("<td class=\"rmse_t\">1.0000000000000002</td>"), std::string::npos);
  EXPECT_NE(html.find("stop, category 1"), std::string::npos);
  EXPECT_EQ(html.find("http"), std::string::npos);  // nothing fetched from anywhere
}

// Baseline and proposed on one page: a row of criteria each, and each figure plots both runs.
TEST(Report, TwoRunsOverlaidAreBothInEveryFigure) {
  const auto tmp = std::filesystem::path(::testing::TempDir());
  write_run(tmp / "baseline.mcap");
  write_run(tmp / "proposed.mcap");
  const auto dir = tmp / "report_overlay";
  const auto page = report::write_report(
      {report::load_run(tmp / "baseline.mcap"), report::load_run(tmp / "proposed.mcap")}, dir);
  std::ifstream in(page);
  const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(html.find("<title>pkm-cell report: baseline vs proposed</title>"), std::string::npos);
  std::size_t rows = 0;
  for (auto at = html.find("<td class=\"rmse_t\">"); at != std::string::npos;
       at = html.find("<td class=\"rmse_t\">", at + 1))
    ++rows;
  EXPECT_EQ(rows, 2u);
  std::ifstream script(dir / "figures" / "figures.gp");
  std::string plot;
  for (std::string line; std::getline(script, line);) {
    if (line.rfind("set output", 0) == 0) plot.clear();
    plot += line + "\n";
    if (line == "unset output") {  // one figure's script: both runs' data in it
      EXPECT_NE(plot.find("run0"), std::string::npos) << plot;
      EXPECT_NE(plot.find("run1"), std::string::npos) << plot;
      EXPECT_NE(plot.find("proposed: "), std::string::npos) << plot;
    }
  }
}

// A redundantly actuated robot (Dual-V): the internal force of each command, from the robot's
// model rebuilt from the recorded description, is what the model itself gives at that pose —
// and a command in the range of R squeezes nothing.
TEST(Report, ARedundantRobotsInternalForceIsComputedFromTheRecordedModel) {
  const auto robot = robots::make_robot("dual_v");
  const auto path = std::filesystem::path(::testing::TempDir()) / "dual_v.mcap";
  const int n = robot.num_actuators(), m = static_cast<int>(robot.home_pose().size());
  ASSERT_GT(n, m);
  robots::Kinematics k;
  ASSERT_EQ(robot.try_kinematics_from_pose(robot.home_pose(), PoseVector::Zero(m), k),
            robots::GeometryStatus::kOk);
  JointMatrix R;
  robot.internal_force_projector(k, R);
  JointVector squeezing(n);
  for (int i = 0; i < n; ++i) squeezing[i] = i % 2 ? 1.0 : -2.0;
  const JointVector moving = R * squeezing;
  {
    recording::McapWriter w(path, "pkm-cell", "report_test");
    recording::RunMetadata meta;
    meta.robot = "dual_v";
    meta.redundant = true;
    meta.robot_text = robots::shipped_robot_text("dual_v");
    meta.internal_force_norm_max = 5;
    for (auto axis : robot.description().axes)
      meta.axes.emplace_back(recording::kAxisNames[static_cast<int>(axis)]);
    for (int j = 0; j < m; ++j) meta.home.push_back(robot.home_pose()[j]);
    w.add_metadata(recording::kRunMetadataName, meta.to_map());
    const auto schema = w.add_schema("pkm::msg::JointState", "omgidl", recording::message_idl());
    const auto state = w.add_channel(schema, "c/state", "cdr");
    const auto command = w.add_channel(
        w.add_schema("pkm::msg::Command", "omgidl", recording::message_idl()), "c/command", "cdr");
    std::vector<std::uint8_t> bytes;
    for (std::uint64_t c = 0; c < 2; ++c) {
      msg::JointState s;
      s.seq(c);
      s.actuator_count(static_cast<std::uint16_t>(n));
      s.pose_count(static_cast<std::uint16_t>(m));
      for (int j = 0; j < m; ++j) s.x()[j] = robot.home_pose()[j];
      ASSERT_TRUE(runtime::serialize(s, bytes));
      w.write_message(state, 0, 2 * c, 0, bytes.data(), bytes.size());
      msg::Command cmd;
      cmd.seq(c);
      cmd.actuator_count(static_cast<std::uint16_t>(n));
      for (int i = 0; i < n; ++i) cmd.tau()[i] = c == 0 ? squeezing[i] : moving[i];
      ASSERT_TRUE(runtime::serialize(cmd, bytes));
      w.write_message(command, 0, 2 * c + 1, 0, bytes.data(), bytes.size());
    }
  }
  const auto run = report::load_run(path);
  ASSERT_EQ(run.internal_force.size(), 2u);
  EXPECT_NEAR(run.internal_force[0], (squeezing - R * squeezing).norm(), 1e-9);
  EXPECT_GT(run.internal_force[0], 0.1);
  EXPECT_NEAR(run.internal_force[1], 0.0, 1e-9);
  EXPECT_EQ(run.internal_force_bound, 5);
}

TEST(Report, NotARecordingIsSaidSo) {
  EXPECT_THROW(report::load_run("/nonexistent/run.mcap"), std::runtime_error);
}

}  // namespace
