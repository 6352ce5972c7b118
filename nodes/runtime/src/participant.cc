#include "pkm/runtime/participant.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include "participant_impl.h"
#include "pkm/runtime/realtime.h"

#ifndef PKM_DEFAULT_DDS_PROFILE
#define PKM_DEFAULT_DDS_PROFILE "deploy/dds/fastdds_loopback.xml"
#endif

namespace pkm::runtime {

using namespace eprosima::fastdds::dds;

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
// restricts it to the nodes listed, each with PKM_RT's setting or its own. Before the DDS
// participant exists, so that every Fast DDS thread inherits it.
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

Participant::Participant(ParticipantConfig config)
    : config_(std::move(config)), impl_(std::make_unique<Impl>()) {
  const std::string who = "node " + config_.node_name + ": ";
  realtime_from_env(config_.node_name);
  if (config_.profile_file.empty()) {
    const char* env = std::getenv("PKM_DDS_PROFILE");
    config_.profile_file = env && *env ? env : PKM_DEFAULT_DDS_PROFILE;
  }
  if (!std::filesystem::exists(config_.profile_file))
    throw RuntimeError(who + "DDS profile file " + config_.profile_file + " does not exist");
  auto* factory = DomainParticipantFactory::get_instance();
  // Explicit loading (dds-notes.md): relying on FASTDDS_DEFAULT_PROFILES_FILE with default QoS
  // still sent multicast discovery off-host in our check.
  if (factory->load_XML_profiles_file(config_.profile_file) != ReturnCode_t::RETCODE_OK)
    throw RuntimeError(who + "cannot load DDS profiles from " + config_.profile_file);
  impl_->participant = factory->create_participant_with_profile(
      static_cast<DomainId_t>(config_.domain_id), config_.profile_name);
  if (!impl_->participant)
    throw RuntimeError(who + "cannot create a participant from profile '" + config_.profile_name +
                       "' of " + config_.profile_file);
  impl_->publisher = impl_->participant->create_publisher(PUBLISHER_QOS_DEFAULT);
  impl_->subscriber = impl_->participant->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  if (!impl_->publisher || !impl_->subscriber)
    throw RuntimeError(who + "cannot create the publisher/subscriber");
  impl_->period_s = config_.period_s;
}

Participant::~Participant() {
  if (impl_->participant) {
    impl_->participant->delete_contained_entities();
    DomainParticipantFactory::get_instance()->delete_participant(impl_->participant);
  }
}

std::string Participant::topic_name(std::string_view name) const {
  return config_.topic_prefix + std::string(name);
}

}  // namespace pkm::runtime
