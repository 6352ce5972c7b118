#pragma once
// What a realtime run's recording says happened, for the tests that inject a fault into a
// running cell: which state the plant had reached when the test acted (the states' steady-clock
// stamps against the test's own clock: one machine, network namespaces included), which
// controller answered which state, and how the run is classified — `checked` (the reaction to the
// injected fault is what was measured) or `disturbed` (the host reacted first: a watchdog or a
// failover before the fault, on a stall that was not injected; the run is then checked for what
// still holds, and counted). No test runs again because it was disturbed: the ledger counts such
// runs and the suite's last test prints how many there were (tests/CMakeLists.txt).
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "supervisor_harness.h"

namespace pkm::cell::testing {

inline std::int64_t steady_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

class RunTimeline {
 public:
  explicit RunTimeline(const std::string& mcap) {
    for (const auto& s : recorded<msg::JointState>(mcap, "state"))
      states_.emplace_back(static_cast<long long>(s.seq()), s.stamp_ns());
    for (const auto& e : recorded<msg::Effort>(mcap, "effort"))
      if (e.ready()) answers_[e.controller_id().c_str()].push_back(static_cast<long long>(e.seq()));
  }
  /// The newest state the plant had stamped at `steady_ns` (the test's clock), −1 before any.
  long long seq_at(std::int64_t steady_ns) const {
    long long seq = -1;
    for (const auto& [k, stamp] : states_)
      if (stamp <= steady_ns && k > seq) seq = k;
    return seq;
  }
  /// Whether controller `id` answered some state after `seq`.
  bool answered_after(const std::string& id, long long seq) const {
    const auto it = answers_.find(id);
    if (it == answers_.end()) return false;
    for (const long long k : it->second)
      if (k > seq) return true;
    return false;
  }

 private:
  std::vector<std::pair<long long, std::int64_t>> states_;
  std::map<std::string, std::vector<long long>> answers_;
};

// One line per classified run in the ledger (PKM_RUN_LEDGER, the build's tests folder): the test,
// the DDS backend, checked|disturbed, why. Printed as well, so a test's own output says it.
inline void note_run(bool disturbed, const std::string& why) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const char* backend = std::getenv("PKM_DDS_BACKEND");
  const std::string line = std::string(info ? info->test_suite_name() : "?") + "." +
                           (info ? info->name() : "?") + " " + (backend ? backend : "fastdds") +
                           (disturbed ? " disturbed " : " checked ") + why;
  std::printf("[run] %s\n", line.c_str());
#ifdef PKM_RUN_LEDGER
  std::ofstream(PKM_RUN_LEDGER, std::ios::app) << line << "\n";
#endif
}

// A stop event of the run before state `seq`, if any (what a host stall before the fault looks
// like when there is no standby).
inline std::optional<msg::Event> stop_before(const std::vector<msg::Event>& events, long long seq) {
  for (const auto& e : events)
    if (e.stop() != msg::STOP_NONE && static_cast<long long>(e.seq()) < seq) return e;
  return std::nullopt;
}

}  // namespace pkm::cell::testing
