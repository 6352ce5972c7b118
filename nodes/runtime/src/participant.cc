#include "pkm/runtime/participant.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <thread>

#include "backend.h"
#include "pkm/layout.h"
#include "pkm/runtime/realtime.h"
#include "security_check.h"

namespace pkm::runtime {

std::string_view to_string(EndpointEvent::Kind kind) noexcept {
  switch (kind) {
    case EndpointEvent::Kind::kMatched:
      return "matched";
    case EndpointEvent::Kind::kUnmatched:
      return "unmatched";
    case EndpointEvent::Kind::kDeadlineMissed:
      return "deadline missed";
    case EndpointEvent::Kind::kLivelinessLost:
      return "liveliness lost";
    case EndpointEvent::Kind::kLivelinessChanged:
      return "liveliness changed";
    case EndpointEvent::Kind::kIncompatibleQos:
      return "incompatible QoS";
    case EndpointEvent::Kind::kSampleLost:
      return "sample lost";
  }
  return "unknown";
}

namespace {
// PKM_RT (realtime.h) for this node. PKM_RT_NODES (comma-separated "NAME" or "NAME=PRIO[:CPU]")
// restricts it to the nodes listed, each with PKM_RT's setting or its own.
void realtime_from_env(const std::string& node) {
  const char* rt = std::getenv("PKM_RT");
  if (!rt || !*rt) return;
  std::string setting = rt;
  if (const char* nodes = std::getenv("PKM_RT_NODES"); nodes && *nodes) {
    std::stringstream list(nodes);
    std::string item;
    bool listed = false;
    while (std::getline(list, item, ',')) {
      const auto eq = item.find('=');
      if (item.substr(0, eq) != node) continue;
      listed = true;
      if (eq != std::string::npos) setting = item.substr(eq + 1);
    }
    if (!listed) return;
  }
  const std::string error = apply_realtime_scheduling_from_string(setting);
  if (!error.empty())
    std::fprintf(stderr, "node %s: PKM_RT: %s (running without it)\n", node.c_str(), error.c_str());
}
}  // namespace

DdsBackend parse_backend(std::string_view name) {
  if (name.empty()) return DdsBackend::kDefault;
  if (name == "fastdds") return DdsBackend::kFastDds;
  if (name == "cyclone") return DdsBackend::kCyclone;
  throw RuntimeError("unknown DDS backend '" + std::string(name) +
                     "'; valid backends: fastdds, cyclone");
}

DdsBackend resolve_backend(DdsBackend backend) {
  if (backend != DdsBackend::kDefault) return backend;
  const char* env = std::getenv("PKM_DDS_BACKEND");
  try {
    backend = parse_backend(env ? env : "");
  } catch (const RuntimeError& e) {
    throw RuntimeError(std::string("PKM_DDS_BACKEND: ") + e.what());
  }
  return backend == DdsBackend::kDefault ? DdsBackend::kFastDds : backend;
}

namespace detail {
void resolve_participant_config(ParticipantConfig& config) {
  const std::string who = "node " + config.node_name + ": ";
  try {
    config.backend = resolve_backend(config.backend);
  } catch (const RuntimeError& e) {
    throw RuntimeError(who + e.what());
  }
  const bool cyclone = config.backend == DdsBackend::kCyclone;
  if (config.profile_xml.empty() && config.profile_file.empty()) {
    const char* env = std::getenv(cyclone ? "PKM_CYCLONE_CONFIG" : "PKM_DDS_PROFILE");
    // The shipped loopback profiles (deploy/dds/), the installed package's own or the tree's.
    config.profile_file = env && *env
                              ? std::string(env)
                              : layout::shipped_file(cyclone ? "deploy/dds/cyclone_loopback.xml"
                                                             : "deploy/dds/fastdds_loopback.xml")
                                    .string();
  }
  if (config.profile_xml.empty() && !std::filesystem::exists(config.profile_file))
    throw RuntimeError(who + (cyclone ? "Cyclone DDS configuration " : "DDS profile file ") +
                       config.profile_file + " does not exist");
  // Fail closed, and say which file and why, before the vendor sees them.
  if (config.security.enabled()) check_security_files(config.security, who);
}

std::string hex(const unsigned char* v, int n) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (int i = 0; i < n; ++i) {
    s += digits[v[i] >> 4];
    s += digits[v[i] & 15];
  }
  return s;
}
}  // namespace detail

Participant::Participant(ParticipantConfig config) : config_(std::move(config)) {
  // Before the DDS participant exists, so that every DDS thread inherits it.
  realtime_from_env(config_.node_name);
  detail::resolve_participant_config(config_);
  impl_ = config_.backend == DdsBackend::kCyclone ? detail::make_cyclone_participant(config_)
                                                  : detail::make_fastdds_participant(config_);
}

Participant::~Participant() = default;

std::vector<RefusedParticipant> Participant::take_refused() {
  std::vector<RefusedParticipant> out;
  if (!impl_->any_refused.exchange(false, std::memory_order_acquire)) return out;
  std::lock_guard<std::mutex> l(impl_->refused_lock);
  out.swap(impl_->refused);
  return out;
}

std::string Participant::topic_name(std::string_view name) const {
  return config_.topic_prefix + std::string(name);
}

// --- Discovery (discovery.h): the backends fill DiscoveryImpl ---------------------------------

std::string vendor_name(unsigned char major, unsigned char minor) {
  switch (major << 8 | minor) {
    case 0x0101:
      return "RTI Connext DDS";
    case 0x0102:
      return "ADLINK OpenSplice";
    case 0x0103:
      return "OCI OpenDDS";
    case 0x0106:
      return "TwinOaks CoreDX";
    case 0x010f:
      return "eProsima Fast DDS";
    case 0x0110:
      return "Eclipse Cyclone DDS";
    case 0x0112:
      return "RustDDS";
    default: {
      char b[24];
      std::snprintf(b, sizeof b, "vendor %02x.%02x", major, minor);
      return b;
    }
  }
}

Discovery::Discovery(ParticipantConfig config) {
  detail::resolve_participant_config(config);
  impl_ = config.backend == DdsBackend::kCyclone ? detail::make_cyclone_discovery(config)
                                                 : detail::make_fastdds_discovery(config);
}

Discovery::~Discovery() = default;

void Discovery::listen(std::chrono::milliseconds duration) {
  const auto until = std::chrono::steady_clock::now() + duration;
  do {
    impl_->poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  } while (std::chrono::steady_clock::now() < until);
  impl_->poll();
}

std::vector<DiscoveredParticipant> Discovery::participants() const {
  std::lock_guard<std::mutex> l(impl_->m);
  std::vector<DiscoveredParticipant> out;
  for (const auto& [guid, p] : impl_->participants)
    if (guid != impl_->own_guid) out.push_back(p);
  return out;
}

std::vector<DiscoveredEndpoint> Discovery::endpoints() const {
  std::lock_guard<std::mutex> l(impl_->m);
  std::vector<DiscoveredEndpoint> out;
  for (const auto* m : {&impl_->writers, &impl_->readers})
    for (const auto& [guid, e] : *m)
      if (e.participant_guid != impl_->own_guid && impl_->participants.count(e.participant_guid))
        out.push_back(e);
  return out;
}

}  // namespace pkm::runtime
