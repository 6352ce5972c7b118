#pragma once
// What DDS discovery knows about a domain: every participant on it — ours and foreign ones, of any
// vendor — and every writer and reader with its topic, type and QoS (RTPS's SPDP/SEDP data: the
// built-in DCPSParticipant/Publication/Subscription topics on Cyclone, the participant
// listener's discovery callbacks on Fast DDS). Through the configured backend: both see every
// vendor, but each hides its own vendor's built-in extras from the other (Cyclone does not list
// Fast DDS's statistics writers, which Fast DDS Monitor reads). Configured like this host's cell
// participants (deploy/), so it hears exactly what they hear. For tools, not for the loop.
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "pkm/runtime/participant.h"

namespace pkm::runtime {
namespace detail {
struct DiscoveryImpl;
}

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
  // The QoS discovery carries (history is not on the wire: it is each endpoint's own business).
  std::string reliability;        ///< "reliable", "best-effort"
  std::string durability;         ///< "volatile", "transient-local", …
  double deadline_s = 0;          ///< 0: none
  double liveliness_lease_s = 0;  ///< 0: infinite
};

class Discovery {
 public:
  /// A discovery-only participant on `config`'s domain, with `config`'s backend and configuration
  /// (defaults as for a Participant).
  explicit Discovery(ParticipantConfig config);
  ~Discovery();
  Discovery(const Discovery&) = delete;
  Discovery& operator=(const Discovery&) = delete;

  /// Listens for `duration`, taking what discovery learns (and forgets: entities that left).
  void listen(std::chrono::milliseconds duration);
  /// Everything alive now, but this tool's own participant.
  std::vector<DiscoveredParticipant> participants() const;
  std::vector<DiscoveredEndpoint> endpoints() const;

 private:
  std::unique_ptr<detail::DiscoveryImpl> impl_;
};

/// The vendor of an RTPS vendor id (the GUID prefix's first two bytes).
std::string vendor_name(unsigned char major, unsigned char minor);

}  // namespace pkm::runtime
