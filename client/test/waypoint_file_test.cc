// Way-point files as a person writes them: without a header, with named columns (absolute times
// or durations, task or joint space), and each mistake named by line and column.
#include "pkm/client/waypoint_file.h"

#include <fstream>

#include <gtest/gtest.h>

namespace pkm::client {
namespace {

std::string file_with(const std::string& text, const std::string& name = "points.csv") {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

std::string error_of(const std::string& text) {
  const auto path = file_with(text, "bad.csv");
  try {
    (void)read_waypoint_file(path, {});
  } catch (const WaypointFileError& e) {
    const std::string what = e.what();
    return what.substr(what.rfind('/') + 1);
  }
  return "read";
}

TEST(WaypointFile, WithoutAHeaderEachLineIsAnOffsetAndItsDuration) {
  Timing timing;
  timing.max_velocity = 0.2;
  const auto g =
      read_waypoint_file(file_with("# pick\n0.03, 0, -0.02\n\n0,0.01,0,0.1,0.4\n"), timing);
  EXPECT_EQ(g.space(), msg::GOAL_TASK_SPACE);
  ASSERT_EQ(g.count(), 2u);
  EXPECT_EQ(g.points()[0].offset()[0], 0.03);
  EXPECT_EQ(g.points()[0].offset()[2], -0.02);
  EXPECT_EQ(g.points()[0].duration_s(), 0.0);
  EXPECT_EQ(g.points()[0].max_velocity(), 0.2);
  EXPECT_EQ(g.points()[1].offset()[3], 0.1);
  EXPECT_EQ(g.points()[1].duration_s(), 0.4);
}

TEST(WaypointFile, AHeaderNamesTheColumnsAndTimesBecomeDurations) {
  const auto g = read_waypoint_file(file_with("t,z,x\n0.5,-0.02,0.03\n1.25,0,0\n"), {});
  ASSERT_EQ(g.count(), 2u);
  EXPECT_EQ(g.points()[0].duration_s(), 0.5);
  EXPECT_EQ(g.points()[0].offset()[0], 0.03);
  EXPECT_EQ(g.points()[0].offset()[2], -0.02);
  EXPECT_EQ(g.points()[1].duration_s(), 0.75);
  const auto joints = read_waypoint_file(file_with("q1,q2,q3,duration_s\n0.1,0.2,0.3,0.6\n"), {});
  EXPECT_EQ(joints.space(), msg::GOAL_JOINT_SPACE);
  ASSERT_EQ(joints.count(), 1u);
  EXPECT_EQ(joints.points()[0].joints()[2], 0.3);
  EXPECT_EQ(joints.points()[0].duration_s(), 0.6);
}

TEST(WaypointFile, EachMistakeIsNamedByLineAndColumn) {
  EXPECT_EQ(error_of("0.1,0.2,zero\n"), "bad.csv:1:9: expected a number, not 'zero'");
  EXPECT_EQ(error_of("x,y,speed\n"),
            "bad.csv:1:5: unknown column 'speed'; expected x, y, z, alpha, q1 … q6, t or "
            "duration_s");
  EXPECT_EQ(error_of("t,x\n1,0\n0.5,0.01\n"),
            "bad.csv:3:1: t must increase (the previous way-point's is 1.000000 s)");
  EXPECT_EQ(error_of("x,q1\n"),
            "bad.csv:1:1: expected task-space columns (x, y, z, alpha) or joint columns "
            "(q1 …), not both");
  EXPECT_EQ(error_of("x,y,z\n1,2\n"), "bad.csv:2:1: expected 3 values, as the header");
  EXPECT_EQ(error_of("1,2\n"),
            "bad.csv:1:1: expected x,y,z[,alpha[,duration_s]] (or a header naming the "
            "columns)");
  EXPECT_EQ(error_of("# nothing\n"), "bad.csv: no way-point");
}

}  // namespace
}  // namespace pkm::client
