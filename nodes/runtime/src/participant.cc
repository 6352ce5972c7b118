#include "pkm/runtime/participant.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "backend.h"
#include "pkm/runtime/realtime.h"

#ifndef PKM_DEFAULT_DDS_PROFILE
#define PKM_DEFAULT_DDS_PROFILE "deploy/dds/fastdds_loopback.xml"
#endif
#ifndef PKM_DEFAULT_CYCLONE_CONFIG
#define PKM_DEFAULT_CYCLONE_CONFIG "deploy/dds/cyclone_loopback.xml"
#endif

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

Participant::Participant(ParticipantConfig config) : config_(std::move(config)) {
  const std::string who = "node " + config_.node_name + ": ";
  // Before the DDS participant exists, so that every DDS thread inherits it.
  realtime_from_env(config_.node_name);
  if (config_.backend == DdsBackend::kDefault) {
    const char* env = std::getenv("PKM_DDS_BACKEND");
    try {
      config_.backend = parse_backend(env ? env : "");
    } catch (const RuntimeError& e) {
      throw RuntimeError(who + "PKM_DDS_BACKEND: " + e.what());
    }
    if (config_.backend == DdsBackend::kDefault) config_.backend = DdsBackend::kFastDds;
  }
  const bool cyclone = config_.backend == DdsBackend::kCyclone;
  if (config_.profile_xml.empty() && config_.profile_file.empty()) {
    const char* env = std::getenv(cyclone ? "PKM_CYCLONE_CONFIG" : "PKM_DDS_PROFILE");
    config_.profile_file =
        env && *env ? env : (cyclone ? PKM_DEFAULT_CYCLONE_CONFIG : PKM_DEFAULT_DDS_PROFILE);
  }
  if (config_.profile_xml.empty() && !std::filesystem::exists(config_.profile_file))
    throw RuntimeError(who + (cyclone ? "Cyclone DDS configuration " : "DDS profile file ") +
                       config_.profile_file + " does not exist");
  impl_ = cyclone ? detail::make_cyclone_participant(config_)
                  : detail::make_fastdds_participant(config_);
}

Participant::~Participant() = default;

std::string Participant::topic_name(std::string_view name) const {
  return config_.topic_prefix + std::string(name);
}

}  // namespace pkm::runtime
