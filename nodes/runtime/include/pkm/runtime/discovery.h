#pragma once
// What DDS discovery knows about a domain: every participant on it — ours and foreign ones, of any
// vendor — and every writer and reader with its topic, type and QoS, from the built-in discovery
// topics (DCPSParticipant, DCPSPublication, DCPSSubscription). Read through Cyclone DDS whatever
// the cell runs on: RTPS discovery is the same on the wire, and Cyclone's built-in topics give it
// as plain samples. Configured like this host's cell participants (deploy/), so it hears exactly
// what they hear. For tools (`pkmctl topics`), not for the loop.
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "pkm/runtime/participant.h"

namespace pkm::runtime {

struct DiscoveredParticipant {
  std::string guid;  ///< the participant's GUID prefix, hex
  std::string
      vendor;  ///< from the GUID's vendor id ("eProsima Fast DDS", "Eclipse Cyclone DDS", …)
  std::string name;       ///< its ENTITY_NAME, if it sends one
  std::string user_data;  ///< its USER_DATA (pkm-cell nodes: deploy::participant_user_data)
};

struct DiscoveredEndpoint {
  std::string participant_guid;
  bool writer = false;
  std::string topic, type;
  std::string reliability, durability,
      history;                    ///< "reliable", "transient-local", "keep-last 1", …
  double deadline_s = 0;          ///< 0: none
  double liveliness_lease_s = 0;  ///< 0: infinite
};

class Discovery {
 public:
  /// A discovery-only participant on `config`'s domain (Cyclone; `config.backend` is ignored, the
  /// configuration must be Cyclone's: a file or generated XML).
  explicit Discovery(const ParticipantConfig& config);
  ~Discovery();
  Discovery(const Discovery&) = delete;
  Discovery& operator=(const Discovery&) = delete;

  /// Listens for `duration`, taking what discovery learns (and forgets: entities that left).
  void listen(std::chrono::milliseconds duration);
  /// Everything alive now, but this tool's own participant.
  std::vector<DiscoveredParticipant> participants() const;
  std::vector<DiscoveredEndpoint> endpoints() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// The vendor of an RTPS vendor id (the GUID prefix's first two bytes).
std::string vendor_name(unsigned char major, unsigned char minor);

}  // namespace pkm::runtime
