#pragma once
// Who the two writers of a start-gate conflict are (issue 26): the core refuses to start when two
// writers claim one controller id, and names them by the runtime's writer ids; an operator needs
// the participants — their node names, hosts and GUIDs. Finding them takes DDS discovery (a
// second or more), so it runs in a thread of its own, asked once from the cycle without
// blocking it; the answer comes back as a line for the log and the event.
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include "pkm/runtime/discovery.h"
#include "pkm/runtime/endpoint.h"
#include "pkm/runtime/participant.h"

namespace pkm::supervisor {

class ConflictNamer {
 public:
  /// `config`: the node's participant configuration (discovery hears what it hears);
  /// `efforts`: the reader whose writer ids the core saw.
  ConflictNamer(runtime::ParticipantConfig config, const runtime::detail::EndpointCore& efforts);
  ~ConflictNamer();
  ConflictNamer(const ConflictNamer&) = delete;
  ConflictNamer& operator=(const ConflictNamer&) = delete;

  /// RT, no allocation: name writers `first` and `second` of controller `id` (a string that
  /// outlives the namer). Only the first call counts.
  void ask(const std::string& id, std::uint64_t first, std::uint64_t second) noexcept;
  /// The two writers' participants, once found (false before, and after they were taken).
  bool take_answer(std::array<std::string, 2>& who);
  /// (Not RT) waits up to `timeout` for an answer asked for (the run may end before it came).
  void wait_for_answer(std::chrono::milliseconds timeout) const;

 private:
  void work();
  static std::string describe(const std::string& guid,
                              const std::vector<runtime::DiscoveredParticipant>& known,
                              bool secure);

  runtime::ParticipantConfig config_;
  const runtime::detail::EndpointCore& efforts_;
  const std::string* id_ = nullptr;
  std::uint64_t first_ = 0, second_ = 0;
  std::atomic<int> phase_{0};  // 0 idle, 1 asked, 2 answered, 3 taken, 4 closing
  std::array<std::string, 2> answer_;
  std::thread thread_;
};

}  // namespace pkm::supervisor
