// A second process for the runtime tests: publishes or subscribes JointState samples through
// pkm::runtime on the loopback profile, and reports what it saw on stdout.
//   runtime_probe publish|subscribe --domain D --prefix P --count N [--kind state|setpoint]
//                 [--linger MS]   (subscribe: keep reporting events MS after the last sample)
//                 [--tag T]       (publish: q[1] = T, so that a subscriber tells writers apart;
//                                  subscribe: reports how many writers the samples named, and
//                                  whether each writer id stood for one tag throughout)
//                 [--gone N]      (subscribe: then waits until N writers are reported gone, and
//                                  reports how many of them had sent samples, and how many
//                                  distinct participants the writers' GUIDs name)
//   runtime_probe churn --domain D --count N   (Fast DDS with statistics on: N participants one
//                 after another, each with a writer and a reader matched to the other churners,
//                 ended after 50–300 ms; prints "churned N")
#include <unistd.h>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <pkm/msg/pkm_msgs.h>

#include "pkm/runtime/node_loop.h"

using namespace pkm::runtime;
using namespace std::chrono_literals;

namespace {

// Participants with Fast DDS statistics begun and ended while others on the domain come and go:
// what hung the plant's process at its end in CI (Fast DDS 2.9 deleting its statistics writers).
int churn(int domain, int count) {
  std::srand(static_cast<unsigned>(getpid()));
  for (int round = 0; round < count; ++round) {
    ParticipantConfig config{"churn", "", "pkm_loopback", domain, "churn/", 1e-3};
    config.backend = DdsBackend::kFastDds;
    config.statistics = true;
    Participant participant(config);
    Writer<pkm::msg::JointState> writer(participant, "state", TopicKind::kState);
    Reader<pkm::msg::JointState> reader(participant, "state", TopicKind::kState);
    pkm::msg::JointState s;
    const auto until =
        std::chrono::steady_clock::now() + std::chrono::milliseconds(50 + std::rand() % 250);
    for (std::uint64_t k = 0; std::chrono::steady_clock::now() < until; ++k) {
      s.seq(k);
      (void)writer.write(s);
      while (reader.take(s)) {
      }
      std::this_thread::sleep_for(1ms);
    }
  }
  std::printf("churned %d\n", count);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  const std::string mode = argv[1];
  int domain = 0, count = 100, linger_ms = 0, gone = 0;
  double tag = 0;
  std::string prefix = "probe/", kind_name = "setpoint";
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--domain")
      domain = std::atoi(argv[i + 1]);
    else if (a == "--prefix")
      prefix = argv[i + 1];
    else if (a == "--count")
      count = std::atoi(argv[i + 1]);
    else if (a == "--kind")
      kind_name = argv[i + 1];
    else if (a == "--linger")
      linger_ms = std::atoi(argv[i + 1]);
    else if (a == "--tag")
      tag = std::atof(argv[i + 1]);
    else if (a == "--gone")
      gone = std::atoi(argv[i + 1]);
  }
  if (mode == "churn") return churn(domain, count);
  const TopicKind kind = kind_name == "state" ? TopicKind::kState : TopicKind::kSetpoint;
  NodeLoop loop;
  loop.handle_shutdown_signals();
  Participant participant({mode, "", "pkm_loopback", domain, prefix, 1e-3});
  std::vector<std::string> seen_events;
  auto note_events = [&] {
    for (const auto& e : loop.drain_events())
      std::printf("event %s %s total %d\n", std::string(to_string(e.kind)).c_str(),
                  e.detail.c_str(), e.total);
  };
  if (mode == "publish") {
    Writer<pkm::msg::JointState> writer(participant, "state", kind);
    loop.watch(writer);
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (writer.core().matched() == 0 && std::chrono::steady_clock::now() < deadline &&
           !loop.stopped()) {
      loop.wait(100ms);
      note_events();
    }
    if (writer.core().matched() == 0) {
      std::printf("no subscriber\n");
      note_events();
      return 3;
    }
    pkm::msg::JointState s;
    for (int k = 0; k < count; ++k) {
      s.seq(static_cast<uint64_t>(k));
      s.actuator_count(3);
      s.q()[0] = 1e-3 * k;
      s.q()[1] = tag;
      s.q()[2] = -2.5;
      if (!writer.write(s)) std::printf("write failed at %d\n", k);
      std::this_thread::sleep_for(1ms);
    }
    loop.wait(500ms);  // let reliable samples drain before the participant goes away
    note_events();
    std::printf("published %d\n", count);
    return 0;
  }
  Reader<pkm::msg::JointState> reader(participant, "state", kind);
  loop.watch(reader);
  int received = 0;
  long long last = -1;
  bool in_order = true, values_ok = true;
  const auto give_up = std::chrono::steady_clock::now() + 20s;
  pkm::msg::JointState s;
  std::vector<std::pair<std::uint64_t, double>> writers;  // id → the tag its samples carry
  std::set<std::string> prefixes;                         // their participants' GUID prefixes
  bool keys_consistent = true;
  bool writers_consistent = true, writers_nonzero = true;
  auto note_writer = [&](std::uint64_t id, double t) {
    writers_nonzero = writers_nonzero && id != 0;
    for (const auto& [w, wt] : writers)
      if (w == id) {
        writers_consistent = writers_consistent && wt == t;
        return;
      }
    for (const auto& [w, wt] : writers) writers_consistent = writers_consistent && wt != t;
    writers.emplace_back(id, t);
    const std::string guid = reader.core().writer_guid(id);
    prefixes.insert(guid.substr(0, 24));  // "" if unknown
    // The participant key: the GUID prefix's first 48 bits.
    keys_consistent =
        keys_consistent && guid.size() == 32 &&
        reader.core().participant_key(id) == std::strtoull(guid.substr(0, 12).c_str(), nullptr, 16);
  };
  std::uint64_t writer = 0;
  while (received < count && std::chrono::steady_clock::now() < give_up && loop.wait(200ms)) {
    while (reader.take(s, writer)) {
      note_writer(writer, s.q()[1]);
      const long long seq = static_cast<long long>(s.seq());
      in_order = in_order && seq > last;
      values_ok =
          values_ok && s.q()[0] == 1e-3 * seq && s.q()[2] == -2.5 && s.actuator_count() == 3;
      last = seq;
      ++received;
    }
    note_events();
  }
  const auto linger_until = std::chrono::steady_clock::now() + std::chrono::milliseconds(linger_ms);
  while (std::chrono::steady_clock::now() < linger_until && loop.wait(10ms)) {
    while (reader.take(s)) ++received;
    note_events();
  }
  if (gone > 0) {
    int reported = 0, known = 0;
    const auto until = std::chrono::steady_clock::now() + 15s;
    std::uint64_t id = 0;
    while (reported < gone && std::chrono::steady_clock::now() < until) {
      loop.wait(50ms);
      while (reader.core().take_gone_writer(id)) {
        ++reported;
        for (const auto& [w, wt] : writers) known += w == id;
      }
    }
    std::printf("gone %d known %d participants %zu%s keys %d\n", reported, known, prefixes.size(),
                prefixes.count("") ? " (a GUID unknown)" : "", keys_consistent);
  }
  std::printf("received %d last %lld in_order %d values_ok %d\n", received, last, in_order,
              values_ok);
  std::printf("writers %zu consistent %d nonzero %d\n", writers.size(), writers_consistent,
              writers_nonzero);
  std::fflush(stdout);
  return received > 0 ? 0 : 1;
}
