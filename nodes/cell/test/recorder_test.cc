// The recorder with real DDS participants on loopback (both vendors, one process: the recorder
// and its writers are what a composed cell has in one process). A sample DDS hands over twice is
// recorded once; samples that only look alike are all recorded.
#include "recorder.h"

#include <unistd.h>
#include <chrono>
#include <filesystem>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include <pkm/msg/pkm_msgs.h>

#include "pkm/recording/mcap.h"
#include "pkm/recording/mcap_series.h"

namespace {

using namespace pkm;
using namespace std::chrono_literals;

class RecorderOnDds : public ::testing::TestWithParam<std::string> {
 protected:
  runtime::ParticipantConfig config(const std::string& node) const {
    runtime::ParticipantConfig c;
    c.node_name = node;
    c.domain_id = GetParam() == "cyclone" ? 227 : 226;  // fixed: one test of each at a time
    c.topic_prefix = "recorder_test/";
    c.backend = runtime::parse_backend(GetParam());
    return c;
  }
  std::filesystem::path file() const {
    return std::filesystem::temp_directory_path() /
           ("recorder_test_" + GetParam() + "_" + std::to_string(getpid()) + ".mcap");
  }
};
INSTANTIATE_TEST_SUITE_P(Backends, RecorderOnDds, ::testing::Values("fastdds", "cyclone"),
                         [](const auto& test) { return test.param; });

msg::SetpointBatch batch(std::uint64_t first_index) {
  msg::SetpointBatch b;
  b.robot_id(7);
  b.count(msg::MAX_SETPOINT_BATCH);
  for (std::uint32_t i = 0; i < b.count(); ++i) {
    b.samples()[i].index(first_index + i);
    b.samples()[i].robot_id(7);
  }
  return b;
}

std::map<std::string, int> messages_per_topic(const std::filesystem::path& path) {
  std::map<std::string, int> n;
  const auto c = recording::read_mcap(path);
  for (const auto& m : c.messages) {
    const auto& topic = c.channels.at(m.channel_id).topic;
    ++n[topic.substr(topic.rfind('/') + 1)];
  }
  return n;
}

// As the logger waits: the loop's wake-ups, its status changes taken (matches counted there).
template <class Cond>
bool wait_for(runtime::NodeLoop& loop, Cond done, std::chrono::milliseconds limit = 10s) {
  const auto until = std::chrono::steady_clock::now() + limit;
  while (!done() && std::chrono::steady_clock::now() < until) {
    loop.wait(5ms);
    (void)loop.drain_events();
  }
  return done();
}

// What Cyclone 0.10 once did to a logger that matched a streaming trajectory (redelivery_filter.h):
// one setpoint batch handed over twice. The same writer writing the same bytes twice is that
// delivery as the recorder sees it. The other writer's equal batch and the repeated state (a
// volatile topic: the lockstep plant re-sends a state it got no command for) are recorded.
TEST_P(RecorderOnDds, ASampleDeliveredTwiceIsRecordedOnce) {
  runtime::Participant logger(config("logger")), trajectory(config("trajectory"));
  long long dropped = -1;
  {
    recording::McapSeries series(file(), "pkm-cell", "recorder_test");
    runtime::NodeLoop loop;
    cell::Recorder recorder(logger, loop, series);
    runtime::Writer<msg::SetpointBatch> setpoints(trajectory, "setpoint",
                                                  runtime::TopicKind::kSetpoint);
    runtime::Writer<msg::SetpointBatch> other(trajectory, "setpoint",
                                              runtime::TopicKind::kSetpoint);
    runtime::Writer<msg::JointState> states(trajectory, "state", runtime::TopicKind::kState);
    // Both ends matched: a best-effort state written before its writer knows the reader is lost.
    for (auto* core : {&setpoints.core(), &other.core(), &states.core()}) loop.watch(*core);
    ASSERT_TRUE(wait_for(loop,
                         [&] {
                           return recorder.matched("setpoint") == 2 &&
                                  recorder.matched("state") == 1 &&
                                  setpoints.core().matched() == 1 && other.core().matched() == 1 &&
                                  states.core().matched() == 1;
                         }))
        << recorder.matched("setpoint") << " setpoint writers, " << recorder.matched("state")
        << " state";
    msg::JointState state;
    state.seq(3);
    ASSERT_TRUE(setpoints.write(batch(736)));
    ASSERT_TRUE(setpoints.write(batch(752)));
    ASSERT_TRUE(setpoints.write(batch(736)));  // the second delivery of the first write
    ASSERT_TRUE(other.write(batch(736)));
    ASSERT_TRUE(states.write(state));
    ASSERT_TRUE(states.write(state));
    std::size_t taken = 0;
    EXPECT_TRUE(wait_for(loop, [&] { return (taken += recorder.take_all()) >= 5; }));
    wait_for(
        loop, [] { return false; }, 200ms);  // whatever else would come
    taken += recorder.take_all();
    EXPECT_EQ(taken, 5u);
    dropped = recorder.repeats_dropped();
    series.finish();
  }
  EXPECT_EQ(dropped, 1);
  const auto n = messages_per_topic(file());
  EXPECT_EQ(n.at("setpoint"), 3);
  EXPECT_EQ(n.at("state"), 2);
  std::filesystem::remove(file());
}

}  // namespace
