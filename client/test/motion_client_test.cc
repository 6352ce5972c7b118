// The client against a cell whose goal reader comes late (real participants, two processes): a
// goal written when only another reader of `goal` had matched (a logger's) still reaches the
// trajectory node, and is answered once.
#include "pkm/client/motion_client.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include "pkm/runtime/cell_topics.h"

namespace pkm::client {
namespace {

using namespace std::chrono_literals;
constexpr int kDomain = 229;

std::string prefix() {
  static const std::string p = "client_test_" + std::to_string(getpid()) + "/";
  return p;
}

runtime::ParticipantConfig config(const std::string& name) {
  runtime::ParticipantConfig c;
  c.node_name = name;
  c.domain_id = kDomain;
  c.topic_prefix = prefix();
  return c;
}

// The cell's side, in a child process: its status writer at once, its goal reader only after
// `late`; answers every goal it takes (queued, copies sent again too, as the desk does); exits
// with the number of distinct goals.
[[noreturn]] void late_cell(std::chrono::milliseconds late) {
  std::set<std::uint64_t> taken;
  {
    runtime::Participant p(config("late_cell"));
    runtime::Writer<msg::GoalStatus> statuses(p, "goal_status", runtime::TopicKind::kGoalStatus);
    std::this_thread::sleep_for(late);
    runtime::Reader<msg::MotionGoal> goals(p, "goal", runtime::TopicKind::kGoal);
    // Up to 6 s, and a second after the first answer (time for copies sent again to come).
    auto until = std::chrono::steady_clock::now() + 6s;
    while (std::chrono::steady_clock::now() < until) {
      for (msg::MotionGoal g; goals.take(g);) {
        msg::GoalStatus s;
        s.robot_id(g.robot_id());
        s.goal_id(g.goal_id());
        s.client(g.client());
        s.state(msg::GOAL_QUEUED);
        (void)statuses.write(s);
        if (taken.insert(g.goal_id()).second && taken.size() == 1)
          until = std::min(until, std::chrono::steady_clock::now() + 1s);
      }
      std::this_thread::sleep_for(10ms);
    }
  }
  _exit(static_cast<int>(taken.size()));
}

TEST(MotionClient, AGoalWrittenBeforeTheCellsReaderMatchedStillReachesIt) {
  (void)prefix();             // the parent's pid names the topics of both processes
  const pid_t cell = fork();  // before any participant of this process
  if (cell == 0) late_cell(1500ms);
  int taken = -1;
  {
    runtime::Participant logger_side(config("logger"));
    runtime::Reader<msg::MotionGoal> logger(logger_side, "goal", runtime::TopicKind::kGoal);
    CellAddress address;
    address.domain = kDomain;
    address.prefix = prefix();
    MotionClient client(address, "test");
    ASSERT_TRUE(client.connect(10s)) << "the logger's reader and the cell's status writer";
    const auto id = client.send(client.move_to(Xyza(0.01, 0, 0, 0), {0.5}));
    const auto answer = client.next_status(8s);
    ASSERT_TRUE(answer.has_value()) << "the goal never reached the cell's late reader";
    EXPECT_EQ(answer->goal_id(), id);
    EXPECT_EQ(answer->state(), msg::GOAL_QUEUED);
    msg::MotionGoal copy;
    EXPECT_TRUE(logger.take(copy));  // the logger got it (and may get the copies sent again)
    int status = 0;
    waitpid(cell, &status, 0);
    taken = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  EXPECT_EQ(taken, 1) << "one goal";
}

}  // namespace
}  // namespace pkm::client
