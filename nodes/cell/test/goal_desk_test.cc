// The trajectory node's goal desk without DDS: each goal answered (queued, or refused with the
// reason and nothing changed), each change of its state reported once as the plant's cycles
// pass, a cancel that ends every goal not done, and the reference streamed from the queue.
#include "goal_desk.h"

#include <vector>

#include <gtest/gtest.h>

#include "pkm/robots/catalogue.h"

namespace {

using pkm::cell::GoalDesk;
namespace msg = pkm::msg;
constexpr std::uint64_t kRobot = 7;
constexpr double kRate = 1000.0;

msg::MotionGoal goal(std::uint64_t id, double x, double y, double z, double seconds,
                     msg::GoalKind kind = msg::GOAL_QUEUE) {
  msg::MotionGoal g;
  g.robot_id(kRobot);
  g.client("app");
  g.goal_id(id);
  g.kind(kind);
  g.count(1);
  g.points()[0].offset({x, y, z, 0});
  g.points()[0].duration_s(seconds);
  return g;
}

struct Reported {
  std::vector<msg::GoalStatus> all;
  void operator()(const msg::GoalStatus& s) { all.push_back(s); }
};

GoalDesk delta_desk() {
  static const auto robot = pkm::robots::make_robot("delta");
  return GoalDesk(robot, robot.nominal_parameters(), kRate, kRobot);
}

TEST(GoalDesk, AGoalIsQueuedThenReportedActiveAndSucceededOnce) {
  auto desk = delta_desk();
  const auto answer = desk.take(goal(11, 0.03, 0, 0, 0.5), 100, 1);
  EXPECT_EQ(answer.state(), msg::GOAL_QUEUED) << answer.reason().c_str();
  EXPECT_EQ(answer.goal_id(), 11u);
  EXPECT_STREQ(answer.client().c_str(), "app");
  EXPECT_EQ(answer.start_seq(), 100u);
  EXPECT_EQ(answer.end_seq(), 600u);
  Reported r;
  desk.report(50, 2, [&](const msg::GoalStatus& s) { r(s); });
  EXPECT_TRUE(r.all.empty());
  for (long long k = 100; k <= 700; k += 20)
    desk.report(k, 3, [&](const msg::GoalStatus& s) { r(s); });
  ASSERT_EQ(r.all.size(), 2u);
  EXPECT_EQ(r.all[0].state(), msg::GOAL_ACTIVE);
  EXPECT_EQ(r.all[1].state(), msg::GOAL_SUCCEEDED);
  EXPECT_DOUBLE_EQ(r.all[1].fraction(), 1.0);
  // Ended goals are forgotten by the queue (memory stays flat); a new id is a new goal.
  EXPECT_EQ(desk.queue().progress(700).size(), 0u);
  EXPECT_EQ(desk.take(goal(12, 0, 0, 0, 0.5), 700, 4).state(), msg::GOAL_QUEUED);
}

TEST(GoalDesk, ARefusedGoalSaysWhyAndChangesNothing) {
  auto desk = delta_desk();
  ASSERT_EQ(desk.take(goal(1, 0.02, 0, 0, 0.4), 0, 0).state(), msg::GOAL_QUEUED);
  std::vector<pkm::trajectory::CartesianSample> before;
  for (long long k = 0; k < 1000; ++k) before.push_back(desk.reference().sample(k / kRate));
  auto other = goal(2, 0.01, 0, 0, 0.4);
  other.robot_id(kRobot + 1);
  EXPECT_EQ(desk.take(other, 10, 0).reason(), "a goal for another robot");
  auto none = goal(3, 0, 0, 0, 0.4);
  none.count(0);
  EXPECT_EQ(desk.take(none, 10, 0).reason(), "expected 1 to 16 way-points, got 0");
  const auto far = desk.take(goal(4, 0, 0, -2.0, 1.0), 10, 0);
  EXPECT_EQ(far.state(), msg::GOAL_REFUSED);
  EXPECT_NE(std::string(far.reason().c_str()).find("outside the workspace"), std::string::npos);
  // Goal 1 sent again (as a client does that heard nothing yet): its status, not taken twice.
  const auto again = desk.take(goal(1, 0, 0, 0, 0.4), 10, 0);
  EXPECT_EQ(again.state(), msg::GOAL_QUEUED) << again.reason().c_str();
  EXPECT_EQ(again.start_seq(), 0u);
  EXPECT_EQ(desk.queue().progress(10).size(), 1u);
  EXPECT_EQ(desk.take(goal(4, 0, 0, -2.0, 1.0), 10, 0).reason(), far.reason());  // refused again
  for (long long k = 0; k < 1000; ++k) {
    const auto s = desk.reference().sample(k / kRate);
    ASSERT_EQ(s.position, before[k].position) << k;
    ASSERT_EQ(s.velocity, before[k].velocity) << k;
  }
}

TEST(GoalDesk, ACancelStopsAndEveryGoalNotDoneIsReportedCanceled) {
  auto desk = delta_desk();
  ASSERT_EQ(desk.take(goal(1, 0.05, 0, 0, 0.5), 0, 0).state(), msg::GOAL_QUEUED);
  ASSERT_EQ(desk.take(goal(2, 0, 0, 0, 0.5), 0, 0).state(), msg::GOAL_QUEUED);
  Reported r;
  desk.report(100, 0, [&](const msg::GoalStatus& s) { r(s); });
  const auto cancel = desk.take(goal(3, 0, 0, 0, 0, msg::GOAL_CANCEL), 250, 0);
  EXPECT_EQ(cancel.state(), msg::GOAL_SUCCEEDED) << cancel.reason().c_str();
  EXPECT_EQ(cancel.start_seq(), 250u);
  EXPECT_GT(cancel.end_seq(), 250u);
  for (long long k = 100; k <= 1200; k += 10)
    desk.report(k, 0, [&](const msg::GoalStatus& s) { r(s); });
  std::vector<std::pair<std::uint64_t, msg::GoalState>> seen;
  for (const auto& s : r.all) seen.emplace_back(s.goal_id(), s.state());
  const std::vector<std::pair<std::uint64_t, msg::GoalState>> expected{
      {1, msg::GOAL_ACTIVE}, {1, msg::GOAL_CANCELED}, {2, msg::GOAL_CANCELED}};
  EXPECT_EQ(seen, expected);
  const auto rest = desk.reference().sample(cancel.end_seq() / kRate);
  EXPECT_EQ(rest.velocity.norm(), 0.0);
}

// A joint-space goal goes where its joints put the platform; one whose joints are no
// configuration of the robot is refused naming the point, and changes nothing.
TEST(GoalDesk, AJointSpaceGoalEndsAtThePoseItsJointsGive) {
  static const auto robot = pkm::robots::make_robot("delta");
  auto desk = delta_desk();
  const pkm::Xyza target(0.02, -0.01, -0.015, 0);
  const pkm::JointVector q = robot.inverse_geometry(robot.pose_from_offset(target));
  auto g = goal(5, 0, 0, 0, 0.6);
  g.space(msg::GOAL_JOINT_SPACE);
  for (int j = 0; j < q.size(); ++j) g.points()[0].joints()[static_cast<std::size_t>(j)] = q[j];
  const auto answer = desk.take(g, 20, 0);
  ASSERT_EQ(answer.state(), msg::GOAL_QUEUED) << answer.reason().c_str();
  const auto end = desk.queue().sample(static_cast<long long>(answer.end_seq()));
  EXPECT_LT((end.position - target).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(end.velocity.norm(), 0.0);
  auto folded = goal(6, 0, 0, 0, 0.6);
  folded.space(msg::GOAL_JOINT_SPACE);
  folded.points()[0].joints({3.0, 3.0, 3.0, 0, 0, 0});
  const auto refused = desk.take(folded, 20, 0);
  EXPECT_EQ(refused.state(), msg::GOAL_REFUSED);
  EXPECT_EQ(std::string(refused.reason().c_str())
                .rfind("point 1: the joint positions are no "
                       "configuration of delta",
                       0),
            0u)
      << refused.reason().c_str();
  EXPECT_EQ(desk.queue().sample(answer.end_seq()).position, end.position);
}

// The supervisor's stop aborts every goal not done, saying which stop; goals are refused until
// the reset, which holds where the robot stands.
TEST(GoalDesk, AStopAbortsTheGoalsAndNewOnesAreRefusedUntilTheReset) {
  auto desk = delta_desk();
  ASSERT_EQ(desk.take(goal(1, 0.03, 0, 0, 0.5), 0, 0).state(), msg::GOAL_QUEUED);
  Reported r;
  desk.report(100, 0, [&](const msg::GoalStatus& s) { r(s); });
  desk.stopped(250, "stop at cycle 250: operator stop");
  desk.report(300, 0, [&](const msg::GoalStatus& s) { r(s); });
  ASSERT_EQ(r.all.size(), 2u);
  EXPECT_EQ(r.all[1].state(), msg::GOAL_ABORTED);
  EXPECT_EQ(r.all[1].end_seq(), 250u);
  EXPECT_STREQ(r.all[1].reason().c_str(), "stop at cycle 250: operator stop");
  const auto refused = desk.take(goal(2, 0, 0, 0, 0.5), 400, 0);
  EXPECT_STREQ(refused.reason().c_str(),
               "the cell is stopped (stop at cycle 250: operator stop): reset it first");
  desk.reset(2000, pkm::Xyza(0.012, 0, 0, 0));
  EXPECT_EQ(desk.reference().sample(2500 / kRate).position, pkm::Xyza(0.012, 0, 0, 0));
  EXPECT_EQ(desk.take(goal(3, 0, 0, 0, 0.5), 2100, 0).state(), msg::GOAL_QUEUED);
}

// A goal sent again after its end is answered with its end, never run twice.
TEST(GoalDesk, AGoalSentAgainAfterItsEndIsAnsweredWithItsEndAndNotRunAgain) {
  auto desk = delta_desk();
  ASSERT_EQ(desk.take(goal(1, 0.02, 0, 0, 0.3), 0, 0).state(), msg::GOAL_QUEUED);
  Reported r;
  for (long long k = 0; k <= 400; k += 50)
    desk.report(k, 0, [&](const msg::GoalStatus& s) { r(s); });
  ASSERT_EQ(r.all.back().state(), msg::GOAL_SUCCEEDED);
  const auto again = desk.take(goal(1, 0.02, 0, 0, 0.3), 500, 7);
  EXPECT_EQ(again.state(), msg::GOAL_SUCCEEDED);
  EXPECT_EQ(again.end_seq(), 300u);
  EXPECT_EQ(again.stamp_ns(), 7);
  EXPECT_EQ(desk.queue().rest_from_k(), 300);  // nothing planned after it
}

// What the stream sends: the queue's sample of each cycle, with the stream's own time.
TEST(GoalDesk, TheReferenceIsTheQueuesSampleOfEachCycle) {
  auto desk = delta_desk();
  ASSERT_EQ(desk.take(goal(1, 0.03, 0.01, 0, 0.3), 40, 0).state(), msg::GOAL_QUEUED);
  for (long long k = 0; k < 600; ++k) {
    const auto a = desk.reference().sample(k / kRate), b = desk.queue().sample(k);
    ASSERT_EQ(a.position, b.position) << k;
    ASSERT_EQ(a.acceleration, b.acceleration) << k;
    ASSERT_DOUBLE_EQ(a.time_s, k / kRate);
  }
}

}  // namespace
