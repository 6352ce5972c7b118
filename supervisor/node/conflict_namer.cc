#include "conflict_namer.h"

#include <chrono>
#include <vector>

#include "pkm/deploy/dds_config.h"
#include "pkm/runtime/discovery.h"

namespace pkm::supervisor {

ConflictNamer::ConflictNamer(runtime::ParticipantConfig config,
                             const runtime::detail::EndpointCore& efforts)
    : config_(std::move(config)), efforts_(efforts), thread_([this] { work(); }) {}

ConflictNamer::~ConflictNamer() {
  phase_.store(4);
  phase_.notify_all();
  thread_.join();
}

void ConflictNamer::ask(const std::string& id, std::uint64_t first, std::uint64_t second) noexcept {
  if (phase_.load() != 0) return;
  id_ = &id;
  first_ = first;
  second_ = second;
  phase_.store(1);
  phase_.notify_all();
}

bool ConflictNamer::take_answer(std::array<std::string, 2>& who) {
  int answered = 2;
  if (!phase_.compare_exchange_strong(answered, 3)) return false;
  who = answer_;
  return true;
}

void ConflictNamer::wait_for_answer(std::chrono::milliseconds timeout) const {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (phase_.load() == 1 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
}

// "participant 'ctrl.arise' (pkm-cell node … on host b, GUID …)", or what is known of it.
std::string ConflictNamer::describe(const std::string& guid,
                                    const std::vector<runtime::DiscoveredParticipant>& known,
                                    bool secure) {
  if (guid.empty()) return "a writer that is gone";
  const std::string prefix = guid.substr(0, 24);
  for (const auto& p : known) {
    if (p.guid != prefix) continue;
    const auto fields = deploy::parse_user_data(p.user_data);
    auto field = [&](const char* key) {
      const auto it = fields.find(key);
      return it == fields.end() ? std::string("?") : it->second;
    };
    std::string s = "participant '" + (p.name.empty() ? std::string("(no name)") : p.name) + "'";
    // Under DDS Security the GUID's first bytes are the identity's hash, not the vendor id.
    const std::string vendor = secure ? std::string() : p.vendor + ", ";
    if (fields.empty()) return s + " (" + vendor + "not a pkm-cell node, GUID " + prefix + ")";
    return s + " (pkm-cell node " + field("node") + " on host " + field("host") + ", GUID " +
           prefix + ")";
  }
  return "participant " + prefix + " (not seen by discovery)";
}

void ConflictNamer::work() {
  phase_.wait(0);
  if (phase_.load() != 1) return;
  // The GUIDs at once, while both writers are matched; then their participants, by discovery
  // (until both are heard of, at most 1.5 s).
  const std::array<std::string, 2> guids = {efforts_.writer_guid(first_),
                                            efforts_.writer_guid(second_)};
  std::vector<runtime::DiscoveredParticipant> known;
  auto found = [&](const std::string& guid) {
    for (const auto& p : known)
      if (!guid.empty() && p.guid == guid.substr(0, 24)) return true;
    return guid.empty();
  };
  try {
    auto config = config_;
    config.node_name += ".discovery";
    runtime::Discovery discovery(config);
    for (int i = 0; i < 15 && !(found(guids[0]) && found(guids[1])); ++i) {
      discovery.listen(std::chrono::milliseconds(100));
      known = discovery.participants();
    }
  } catch (const std::exception&) {
    // Without discovery: the GUIDs alone.
  }
  const bool secure = config_.security.enabled();
  answer_ = {describe(guids[0], known, secure), describe(guids[1], known, secure)};
  int asked = 1;
  phase_.compare_exchange_strong(asked, 2);
}

}  // namespace pkm::supervisor
