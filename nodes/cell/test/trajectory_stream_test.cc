// The trajectory node's logic without DDS (TrajectoryStream): a window ahead of the plant in
// whole batches, the reference and the joints it gives, the run's last setpoint flagged, and a
// resume that re-streams from its cycle as its segment (a refused one changes nothing).
#include "trajectory_stream.h"

#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "pkm/trajectory/builtin.h"

namespace pkm::cell {
namespace {

constexpr std::uint64_t kRobot = 42;
constexpr double kDt = 1e-3;
constexpr long long kBlock = msg::MAX_SETPOINT_BATCH;

struct Rig {
  robots::ParallelRobot robot = robots::make_robot("delta");
  std::unique_ptr<trajectory::Trajectory> traj = trajectory::make_builtin("delta_pick_and_place");
  std::vector<msg::SetpointBatch> written;
  TrajectoryStream stream;
  explicit Rig(long long samples) : stream(*traj, robot, kDt, samples, kRobot) {}
  void fill(long long plant_cycle, int window) {
    stream.fill(plant_cycle, window, [&](const msg::SetpointBatch& b) { written.push_back(b); });
  }
  std::vector<std::uint64_t> indices() const {
    std::vector<std::uint64_t> out;
    for (const auto& b : written)
      for (std::uint32_t i = 0; i < b.count(); ++i) out.push_back(b.samples()[i].index());
    return out;
  }
};

TEST(TrajectoryStream, StreamsAWindowAheadOfThePlantInWholeBatches) {
  Rig rig(1000);
  rig.fill(-1, 100);  // indices 0 … 99 are in the window; the batch of 96 … 111 is finished
  EXPECT_EQ(rig.stream.published(), 7 * kBlock);
  EXPECT_EQ(rig.written.size(), 7u);
  for (const auto& b : rig.written) EXPECT_EQ(b.count(), static_cast<std::uint32_t>(kBlock));
  rig.fill(-1, 100);  // no progress: nothing more
  EXPECT_EQ(rig.written.size(), 7u);
  rig.fill(150, 100);  // up to 250, to the end of its batch (255)
  EXPECT_EQ(rig.stream.published(), 16 * kBlock);
  const auto k = rig.indices();
  for (std::size_t i = 0; i < k.size(); ++i) ASSERT_EQ(k[i], i);
}

TEST(TrajectoryStream, ASetpointCarriesTheReferenceAndItsJoints) {
  Rig rig(1000);
  const long long k = 400;  // mid-motion
  const auto sp = rig.stream.setpoint(k);
  const auto s = rig.traj->sample(k * kDt);
  const auto back = decode(sp);  // as SetpointBuffer reads it
  EXPECT_DOUBLE_EQ(back.time_s, s.time_s);
  for (int a = 0; a < 4; ++a) {
    EXPECT_DOUBLE_EQ(back.position[a], s.position[a]);
    EXPECT_DOUBLE_EQ(back.velocity[a], s.velocity[a]);
    EXPECT_DOUBLE_EQ(back.acceleration[a], s.acceleration[a]);
  }
  references::JointReference ref;
  robots::Kinematics kin;
  ASSERT_EQ(references::joint_reference(rig.robot, s, ref, kin), robots::GeometryStatus::kOk);
  for (int i = 0; i < rig.robot.num_actuators(); ++i) EXPECT_DOUBLE_EQ(sp.qd()[i], ref.q[i]);
  EXPECT_EQ(sp.robot_id(), kRobot);
  EXPECT_EQ(sp.actuator_count(), rig.robot.num_actuators());
  EXPECT_EQ(sp.pose_count(), 4);
  EXPECT_EQ(sp.flags(), 0u);
}

TEST(TrajectoryStream, TheRunsLastSetpointIsFlaggedAndEndsItsBatch) {
  Rig rig(50);
  rig.fill(-1, 1000);
  EXPECT_EQ(rig.stream.published(), 50);
  ASSERT_EQ(rig.written.size(), 4u);  // 16 + 16 + 16 + 2
  const auto& last = rig.written.back();
  EXPECT_EQ(last.count(), 2u);
  EXPECT_EQ(last.samples()[1].index(), 49u);
  EXPECT_EQ(last.samples()[1].flags(), msg::SETPOINT_FLAG_LAST);
}

TEST(TrajectoryStream, AResumeStreamsAgainFromItsCycleAsItsSegment) {
  Rig rig(1000);
  rig.fill(-1, 200);
  msg::Resume r;
  r.robot_id(kRobot);
  r.segment(1);
  r.pause_seq(100);
  r.resume_seq(150);
  r.reentry_cycles(0);  // refused by the reference: nothing changes
  EXPECT_THROW(rig.stream.resume(r), std::invalid_argument);
  EXPECT_EQ(rig.stream.segment(), 0u);
  EXPECT_EQ(rig.stream.published(), 13 * kBlock);
  r.reentry_cycles(50);
  rig.stream.resume(r);
  EXPECT_EQ(rig.stream.segment(), 1u);
  EXPECT_EQ(rig.stream.published(), 150);
  rig.written.clear();
  rig.fill(-1, 200);  // 150 … 207: the first batch ends at its block (159)
  ASSERT_FALSE(rig.written.empty());
  EXPECT_EQ(rig.written[0].samples()[0].index(), 150u);
  EXPECT_EQ(rig.written[0].count(), 10u);
  for (const auto& b : rig.written)
    for (std::uint32_t i = 0; i < b.count(); ++i) EXPECT_EQ(b.samples()[i].segment(), 1u);
  EXPECT_EQ(rig.stream.published(), 13 * kBlock);
}

}  // namespace
}  // namespace pkm::cell
