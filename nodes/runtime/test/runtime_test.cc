// pkm::runtime between real processes on loopback, on each backend (Fast DDS and Cyclone DDS):
// samples arrive typed, complete and in order; a QoS mismatch between two nodes is reported as an
// event on both sides, not silently ignored; nothing leaves loopback.
#include <unistd.h>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "loopback_watch.h"
#include "msgs_samples.h"  // idl/test
#include "pkm/runtime/message_traits.h"
#include "pkm/runtime/node_loop.h"
#include "pkm/runtime/qos.h"

namespace {

// Every process-level test runs once per backend (the probe takes it from PKM_DDS_BACKEND).
class Runtime : public ::testing::TestWithParam<std::string> {
 protected:
  // Each test on its own domain, so concurrent test processes (and backends) never meet.
  int test_domain(int offset) const {
    const int backend = GetParam() == "cyclone" ? 50 : 0;
    return 100 + (static_cast<int>(getpid()) * 7 + offset + backend) % 100;
  }
  std::string probe(const std::string& args) const {
    return "PKM_DDS_BACKEND=" + GetParam() + " " + std::string(PKM_RUNTIME_PROBE) + " " + args;
  }
};
INSTANTIATE_TEST_SUITE_P(Backends, Runtime, ::testing::Values("fastdds", "cyclone"),
                         [](const auto& test) { return test.param; });

using pkm::testing::run;

// The Cyclone backend copies every message between the pkm::msg class and idlc's C struct. Every
// member is set from a seed (idl/test/msgs_samples.h) and must come back equal; two seeds differ
// in every member, so each comparison can fail (a member the copy forgot would come back zero).
template <class Msg>
Msg through_cyclone(const Msg& in) {
  const auto type = pkm::runtime::make_type_support<Msg>();
  alignas(16) unsigned char c_sample[8192] = {};  // > the largest C type (SetpointBatch)
  type->to_cyclone(&in, c_sample);
  Msg out;
  type->from_cyclone(c_sample, &out);
  return out;
}

template <class Msg>
void expect_survives_cyclone_copy(Msg (*make)(int), const char* name) {
  pkm_test::Diff same, different;
  compare(make(1), through_cyclone(make(1)), same);
  EXPECT_TRUE(same.differing.empty()) << name << ": " << same.names();
  compare(make(1), make(2), different);
  EXPECT_EQ(different.differing.size(), static_cast<std::size_t>(different.checked)) << name;
}

TEST(CycloneTypes, EveryMemberOfEveryMessageSurvivesTheCopy) {
  using namespace pkm_test;
  expect_survives_cyclone_copy(make_joint_state, "JointState");
  expect_survives_cyclone_copy(make_setpoint_batch, "SetpointBatch");
  expect_survives_cyclone_copy(make_effort, "Effort");
  expect_survives_cyclone_copy(make_command, "Command");
  expect_survives_cyclone_copy(make_node_status, "NodeStatus");
  expect_survives_cyclone_copy(make_event, "Event");
  expect_survives_cyclone_copy(make_rejection, "Rejection");
  expect_survives_cyclone_copy(make_run_result, "RunResult");
  expect_survives_cyclone_copy(make_resume, "Resume");
  expect_survives_cyclone_copy(make_active_controller, "ActiveController");
  expect_survives_cyclone_copy(make_request, "Request");
  expect_survives_cyclone_copy(make_reply, "Reply");
  expect_survives_cyclone_copy(make_motion_goal, "MotionGoal");
  expect_survives_cyclone_copy(make_goal_status, "GoalStatus");
}

// A burst within the setpoint topic's history depth (127 batches: twice the streamed window)
// arrives whole and in order; beyond the depth a keep-last writer may overwrite what a slow
// reader has not acknowledged (seen with 200 in a clean-clone suite once the depth was counted
// in batches).
TEST_P(Runtime, ReliableSamplesCrossProcessesCompleteAndInOrder) {
  static_assert(2 * pkm::runtime::kSetpointWindow / pkm::msg::MAX_SETPOINT_BATCH + 2 > 100);
  const std::string common =
      " --domain " + std::to_string(test_domain(1)) + " --prefix t1/ --count 100";
  std::string subscriber_output;
  std::thread sub(
      [&] { subscriber_output = run(probe("subscribe" + common + " --kind setpoint")); });
  const std::string publisher_output = run(probe("publish" + common + " --kind setpoint"));
  sub.join();
  EXPECT_NE(publisher_output.find("published 100"), std::string::npos) << publisher_output;
  EXPECT_NE(subscriber_output.find("received 100 last 99 in_order 1 values_ok 1"),
            std::string::npos)
      << subscriber_output;
  EXPECT_NE(subscriber_output.find("event matched"), std::string::npos) << subscriber_output;
}

TEST_P(Runtime, QosMismatchIsReportedOnBothSides) {
  // The writer offers the state QoS (best-effort, volatile), the reader requests the setpoint
  // QoS (reliable, transient-local): DDS would silently never deliver; the runtime reports it,
  // naming the last offending policy.
  const std::string common =
      " --domain " + std::to_string(test_domain(2)) + " --prefix t2/ --count 20";
  std::string subscriber_output;
  std::thread sub([&] {
    subscriber_output = run("timeout 3 env " + probe("subscribe" + common + " --kind setpoint"));
  });
  const std::string publisher_output =
      run("timeout 3 env " + probe("publish" + common + " --kind state"));
  sub.join();
  const std::regex incompatible("event incompatible QoS (RELIABILITY|DURABILITY)");
  EXPECT_TRUE(std::regex_search(subscriber_output, incompatible)) << subscriber_output;
  EXPECT_TRUE(std::regex_search(publisher_output, incompatible)) << publisher_output;
  EXPECT_NE(subscriber_output.find("received 0"), std::string::npos) << subscriber_output;
  EXPECT_NE(publisher_output.find("no subscriber"), std::string::npos) << publisher_output;
}

TEST_P(Runtime, WithDdsTimersADeadlineMismatchIsReportedOnBothSides) {
  // PKM_DDS_TIMERS=1: DEADLINE and liveliness are DDS policies again. The writer offers the
  // setpoint QoS (no DEADLINE, no liveliness lease), the reader requests the state QoS
  // (DEADLINE 2 ms, lease 50 ms): incompatible, reported on both sides.
  const std::string common =
      " --domain " + std::to_string(test_domain(4)) + " --prefix t4/ --count 20";
  std::string subscriber_output;
  std::thread sub([&] {
    subscriber_output =
        run("timeout 3 env PKM_DDS_TIMERS=1 " + probe("subscribe" + common + " --kind state"));
  });
  const std::string publisher_output =
      run("timeout 3 env PKM_DDS_TIMERS=1 " + probe("publish" + common + " --kind setpoint"));
  sub.join();
  const std::regex incompatible("event incompatible QoS (DEADLINE|LIVELINESS)");
  EXPECT_TRUE(std::regex_search(subscriber_output, incompatible)) << subscriber_output;
  EXPECT_TRUE(std::regex_search(publisher_output, incompatible)) << publisher_output;
  EXPECT_NE(subscriber_output.find("received 0"), std::string::npos) << subscriber_output;
}

TEST_P(Runtime, LoopTopicsReportDeadlineMissesAndLivelinessWithoutDdsTimers) {
  // The state topic (DEADLINE 2 periods, lease 50 periods, checked by the runtime from sample
  // times): while samples flow, no miss; once the writer stops (it lingers 500 ms before it
  // exits), the reader reports missed deadlines and then its writer as not alive.
  const std::string common = " --domain " + std::to_string(test_domain(5)) + " --prefix t5/";
  std::string subscriber_output;
  std::thread sub([&] {
    subscriber_output = run(probe("subscribe" + common + " --count 150 --kind state --linger 400"));
  });
  const std::string publisher_output = run(probe("publish" + common + " --count 200 --kind state"));
  sub.join();
  EXPECT_NE(publisher_output.find("published 200"), std::string::npos) << publisher_output;
  EXPECT_TRUE(
      std::regex_search(subscriber_output, std::regex("event liveliness changed .* total 1")))
      << subscriber_output;
  EXPECT_NE(subscriber_output.find("event deadline missed"), std::string::npos)
      << subscriber_output;
  EXPECT_NE(subscriber_output.find("event liveliness changed 1 not alive total 0"),
            std::string::npos)
      << subscriber_output;
}

// Issue 26: a reader learns which writer sent each sample — a 64-bit id, never 0, the same for
// every sample of one writer and different between writers (two publisher processes, each
// tagging its samples): what the supervisor binds controller ids to. When a writer leaves, the
// reader is told under that id (a controller restarted may bind its id again), and a matched
// writer's GUID names its participant (the start gate's refusal names both writers of an id).
TEST_P(Runtime, EachSampleNamesItsWriter) {
  const std::string common = " --domain " + std::to_string(test_domain(7)) + " --prefix t7/";
  std::string subscriber_output;
  std::thread sub(
      [&] { subscriber_output = run(probe("subscribe" + common + " --count 200 --gone 2")); });
  std::string a, b;  // each writer's burst within the history depth (as above)
  std::thread pa([&] { a = run(probe("publish" + common + " --count 100 --tag 1")); });
  b = run(probe("publish" + common + " --count 100 --tag 2"));
  pa.join();
  sub.join();
  EXPECT_NE(a.find("published 100"), std::string::npos) << a;
  EXPECT_NE(b.find("published 100"), std::string::npos) << b;
  EXPECT_NE(subscriber_output.find("writers 2 consistent 1 nonzero 1"), std::string::npos)
      << subscriber_output;
  // Both publishers exited: both reported gone, under the ids their samples had; their GUIDs
  // (while matched) named two participants.
  EXPECT_NE(subscriber_output.find("gone 2 known 2 participants 2 keys 1\n"), std::string::npos)
      << subscriber_output;
}

// Every interface but loopback, watched while two nodes discover each other and exchange data:
// any UDP packet there means a profile fell back to defaults (dds-notes.md).
TEST_P(Runtime, StaysOnLoopback) {
  pkm::testing::LoopbackWatch watch(8);
  ASSERT_TRUE(watch.ok()) << watch.why();
  // A burst within the setpoint topic's history depth (127 samples since setpoints travel in
  // batches): 300 lost 5 to the keep-last writer under the suite's load ("sample lost").
  const std::string common =
      " --domain " + std::to_string(test_domain(3)) + " --prefix t3/ --count 100";
  std::string subscriber_output;
  std::thread sub(
      [&] { subscriber_output = run(probe("subscribe" + common + " --kind setpoint")); });
  const std::string publisher_output = run(probe("publish" + common + " --kind setpoint"));
  sub.join();
  EXPECT_NE(subscriber_output.find("received 100"), std::string::npos) << subscriber_output;
  EXPECT_EQ(watch.finish(), "");
}

// A generic DDS tool with no compiled-in types (type_lookup_probe: Cyclone's API only) finds a
// node's writer through discovery and, for a Cyclone node, resolves its type by type lookup and
// decodes its samples. A Fast DDS node sends no type information (fastddsgen without -typeobject;
// with it, Debian 12's Fast DDS 2.9 and Cyclone 0.10 stop interoperating: deploy/dds/README.md):
// the tool sees the writer and its type name, and says it cannot resolve it.
TEST_P(Runtime, AGenericToolResolvesTheTypeOfACycloneWriterByTypeLookup) {
  const std::string common =
      " --domain " + std::to_string(test_domain(4)) + " --prefix t4/ --count 4000";
  std::string publisher_output;
  std::thread pub([&] { publisher_output = run(probe("publish" + common + " --kind state")); });
  const std::string tool =
      run(std::string(PKM_TYPE_LOOKUP_PROBE) + " --domain " + std::to_string(test_domain(4)) +
          " --topic t4/state --timeout 6 --config " + PKM_CYCLONE_LOOPBACK);
  pub.join();
  std::printf("[figure] %s: %s", GetParam().c_str(), tool.c_str());
  if (GetParam() == "cyclone") {
    EXPECT_NE(tool.find("resolved pkm::msg::JointState"), std::string::npos) << tool;
    EXPECT_NE(tool.find("sample of pkm::msg::JointState decoded with the resolved type"),
              std::string::npos)
        << tool;
  } else {
    EXPECT_NE(tool.find("writer of t4/state (type pkm::msg::JointState) found, without type "
                        "information"),
              std::string::npos)
        << tool;
  }
}

// A loop topic between two participants of one process (two components of a composed process)
// and a reader in another process. In the process: every sample once, in order, from a writer it
// can name and see leave — on Cyclone by the runtime's intra-process delivery (no DDS between
// them: local_matched counts it), on Fast DDS by the vendor's. Outside: the same writes on DDS.
TEST_P(Runtime, ALoopTopicReachesItsProcessOnceAndOtherProcessesOverDds) {
  using namespace pkm::runtime;
  using namespace std::chrono_literals;
  const int domain = test_domain(9);
  std::string remote;
  std::thread sub([&] {
    remote = run(probe("subscribe --domain " + std::to_string(domain) +
                       " --prefix t9/ --count 20 --kind state"));
  });
  ParticipantConfig config{"writer", "", "pkm_loopback", domain, "t9/", 1e-3};
  config.backend = parse_backend(GetParam());
  Participant writing(config);
  config.node_name = "reader";
  Participant reading(config);
  NodeLoop loop;
  auto writer = std::make_unique<Writer<pkm::msg::JointState>>(writing, "state", TopicKind::kState);
  Reader<pkm::msg::JointState> reader(reading, "state", TopicKind::kState, 200);
  loop.watch(writer->core());
  loop.watch(reader.core());
  auto wait_until = [&](auto done, std::chrono::milliseconds limit = 20s) {
    const auto until = std::chrono::steady_clock::now() + limit;
    while (!done() && std::chrono::steady_clock::now() < until) {
      loop.wait(10ms);
      (void)loop.drain_events();
    }
    return done();
  };
  ASSERT_TRUE(wait_until([&] {
    return writer->core().matched() == 2 && reader.core().matched() == 1;
  })) << writer->core().matched()
      << " readers, " << reader.core().matched() << " writers";
  const int local = GetParam() == "cyclone" ? 1 : 0;
  EXPECT_EQ(writer->core().local_matched(), local);
  EXPECT_EQ(reader.core().local_matched(), local);
  pkm::msg::JointState s;
  s.actuator_count(3);
  for (int k = 0; k < 100; ++k) {
    s.seq(static_cast<std::uint64_t>(k));
    s.q()[0] = 1e-3 * k;
    s.q()[2] = -2.5;
    ASSERT_TRUE(writer->write(s));
    std::this_thread::sleep_for(2ms);
  }
  std::vector<std::uint64_t> seqs;
  std::uint64_t from = 0;
  ASSERT_TRUE(wait_until([&] {
    while (reader.take(s, from)) seqs.push_back(s.seq());
    return seqs.size() >= 100;
  }));
  wait_until([] { return false; }, 300ms);  // a second copy would come meanwhile
  while (reader.take(s, from)) seqs.push_back(s.seq());
  ASSERT_EQ(seqs.size(), 100u) << "a sample arrived twice";
  for (std::size_t k = 0; k < seqs.size(); ++k) EXPECT_EQ(seqs[k], k);
  EXPECT_NE(from, 0u);
  EXPECT_EQ(reader.core().writer_guid(from).size(), 32u);
  sub.join();
  EXPECT_NE(remote.find("received 20 "), std::string::npos) << remote;
  EXPECT_NE(remote.find("in_order 1 values_ok 1"), std::string::npos) << remote;
  writer.reset();
  std::uint64_t gone = 0;
  bool left = false;
  EXPECT_TRUE(wait_until([&] { return left = left || reader.core().take_gone_writer(gone); }));
  EXPECT_EQ(gone, from);
}

// Fast DDS 2.9 deleting a participant's statistics writers (delete_contained_entities) sends the
// writer's removal, whose EDP packet the statistics module writes to a statistics writer being
// deleted: the thread waits on itself (seen in CI: the plant's process at its end), or reads freed
// memory (a crash, seen here). Four processes begin and end participants with statistics on
// among one another; each must get through its 30. Before the fix, two or three of four hung or
// crashed within 30 rounds in each of two tries; `timeout` turns a hang into a failure.
TEST(FastDdsStatistics, ParticipantsEndWhileOthersOnTheDomainComeAndGo) {
  const int domain = 100 + (static_cast<int>(getpid()) * 7 + 23) % 100;
  const std::string command = "timeout 120 " + std::string(PKM_RUNTIME_PROBE) + " churn --domain " +
                              std::to_string(domain) + " --count 30";
  std::vector<std::string> outputs(4);
  std::vector<std::thread> churners;
  for (auto& out : outputs) churners.emplace_back([&out, &command] { out = run(command); });
  for (auto& t : churners) t.join();
  for (const auto& out : outputs) EXPECT_NE(out.find("churned 30"), std::string::npos) << out;
}

}  // namespace
