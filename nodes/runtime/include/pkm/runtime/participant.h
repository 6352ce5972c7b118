#pragma once
// The one DDS layer every process uses (Fast DDS or Cyclone DDS backend, runtime/src/backend.h).
// A Participant is created from an explicitly loaded configuration (the loopback one by default:
// a Fast DDS XML profile, or a Cyclone XML configuration) and makes typed writers and readers
// whose QoS comes from qos.h. Status
// changes (deadline missed, liveliness, incompatible QoS, matching) are surfaced as events that
// the node loop drains; node code never sees a vendor type.
#include <chrono>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "pkm/runtime/qos.h"

namespace pkm::runtime {

class RuntimeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Which DDS implementation a participant uses. Every participant of one graph uses the same
/// (the two interoperate on the wire only as far as RTPS does; we do not rely on it).
enum class DdsBackend {
  kDefault,  ///< $PKM_DDS_BACKEND ("fastdds" or "cyclone"), else Fast DDS
  kFastDds,  ///< Fast DDS 2.9 (C++ API)
  kCyclone,  ///< Cyclone DDS 0.10 (C API)
};
/// "fastdds", "cyclone", or "" (kDefault); anything else: RuntimeError naming the valid ones.
DdsBackend parse_backend(std::string_view name);
/// The vendor a participant of `backend` gets: kDefault resolved ($PKM_DDS_BACKEND, else Fast
/// DDS); RuntimeError on a bad $PKM_DDS_BACKEND.
DdsBackend resolve_backend(DdsBackend backend);

/// DDS Security (OMG builtin plugins: PKI-DH authentication, permissions access control,
/// AES-GCM-GMAC cryptography) for one identity: absolute paths of its files, as `pkmctl security
/// init` writes them (deploy/security.h). No certificate: a participant without security.
struct SecurityFiles {
  std::string identity_ca, certificate, private_key;
  std::string permissions_ca, governance, permissions;  ///< the documents: their .p7s
  bool enabled() const { return !certificate.empty(); }
  /// The files of `identity` in a directory made by `pkmctl security init`: the CAs and the
  /// governance at its top, the identity's certificate, key and permissions in DIR/<identity>/.
  static SecurityFiles in(const std::string& dir, const std::string& identity) {
    const std::string own = dir + "/" + identity + "/";
    return {dir + "/identity_ca.pem",    own + "cert.pem",        own + "key.pem",
            dir + "/permissions_ca.pem", dir + "/governance.p7s", own + "permissions.p7s"};
  }
};

/// The participant key (first 48 bits of the GUID prefix) that DDS Security gives a participant
/// authenticated with the certificate in `certificate_file`: bit 1, then the first 47 bits of
/// SHA-256 of the certificate's subject name, DER (DDS Security 1.1 §9.3.3). RuntimeError naming
/// the file when it cannot be read (`who`: the message prefix).
std::uint64_t identity_participant_key(const std::string& certificate_file, const std::string& who);

struct ParticipantConfig {
  std::string node_name;  ///< for events and logs
  /// Fast DDS: the XML profiles file; Cyclone: its XML configuration. Empty: $PKM_DDS_PROFILE
  /// (Fast DDS) or $PKM_CYCLONE_CONFIG (Cyclone), else the installed loopback one.
  std::string profile_file;
  std::string profile_name = "pkm_loopback";  ///< Fast DDS profile name (Cyclone: unused)
  int domain_id = 0;
  std::string topic_prefix;  ///< e.g. "cell1/delta/": every topic name is prefixed
  double period_s = 1e-3;    ///< the loop period the QoS deadlines are derived from
  DdsBackend backend = DdsBackend::kDefault;
  /// The configuration itself (Fast DDS profiles or Cyclone XML, as generated for a host of a
  /// multi-host graph by deploy/); when set, `profile_file` is not read.
  std::string profile_xml = {};
  bool statistics = false;  ///< Fast DDS: publish the statistics topics (Fast DDS Monitor)
  /// The participant's USER_DATA, seen by every other participant's discovery: pkm-cell's nodes
  /// say who they are (`pkmctl topics` tells them from foreign participants).
  std::string user_data = {};
  SecurityFiles security = {};
};

/// A status change of one endpoint, as the node loop reports it.
struct EndpointEvent {
  enum class Kind {
    kMatched,            ///< a remote endpoint matched (count in `total`)
    kUnmatched,          ///< a matched remote endpoint went away
    kDeadlineMissed,     ///< offered or requested DEADLINE missed
    kLivelinessLost,     ///< (writer) we failed to assert liveliness
    kLivelinessChanged,  ///< (reader) a writer became alive / not alive
    kIncompatibleQos,    ///< a remote endpoint on this topic has incompatible QoS
    kSampleLost,         ///< (reader) samples lost
  };
  Kind kind;
  std::string topic;
  int total = 0;   ///< the status's total count (or alive count for liveliness)
  int change = 0;  ///< since the last report
  std::string detail;
};
std::string_view to_string(EndpointEvent::Kind kind) noexcept;

/// A remote participant that DDS Security refused (its authentication or its permissions failed),
/// as the vendor reports it.
struct RefusedParticipant {
  std::string guid;  ///< its GUID prefix, hex
  std::string why;
};

namespace detail {
class EndpointCore;
struct TypeFactory;
}  // namespace detail

class Participant {
 public:
  /// Loads the configuration and creates the backend's participant; throws RuntimeError naming
  /// the step that failed (backend, file, profile, domain, participant …).
  explicit Participant(ParticipantConfig config);
  ~Participant();
  Participant(const Participant&) = delete;  // owns DDS entities
  Participant& operator=(const Participant&) = delete;

  const ParticipantConfig& config() const { return config_; }
  /// The full DDS topic name for `name` (prefix + name; '/' are legal in DDS topic names).
  std::string topic_name(std::string_view name) const;

  /// The remote participants DDS Security refused since the last call (thread-safe; no lock and
  /// no allocation when there are none), as each vendor reports them: Fast DDS by its participant
  /// listener's authentication callback; Cyclone DDS 0.10, which has no such callback, in its log
  /// (a process-wide log sink reads it; deploy/dds/README.md). Neither reports a participant
  /// without DDS Security: it is ignored.
  std::vector<RefusedParticipant> take_refused();

  struct Impl;  // the backend's (runtime/src/backend.h)
  Impl& impl() { return *impl_; }

 private:
  ParticipantConfig config_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pkm::runtime
