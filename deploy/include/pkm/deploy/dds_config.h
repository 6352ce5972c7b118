#pragma once
// deploy/: how a graph maps onto cell machines. Pure: text in, text out (no DDS, no processes).
//
// A participant's DDS configuration. A graph without `host` sections runs on one machine with the
// installed loopback configuration (deploy/dds/*_loopback.xml). A graph with hosts generates each
// host's configuration from the host list, for both vendors alike: UDPv4 on the host's own
// address only (interface whitelist), every host's address as a unicast discovery peer (the
// standard RTPS port mapping, participant ids probed on each), multicast off, shared memory off.
// Nothing is ever sent to an address that is not one of the graph's hosts.
#include <map>
#include <string>
#include <vector>

#include "pkm/config/graph.pb.h"
#include "pkm/scenarios/graph.h"

namespace pkm::deploy {

/// Everything a participant needs to be created as the graph says (runtime::ParticipantConfig).
struct DdsConfig {
  std::string backend;       ///< "fastdds", "cyclone", or "" (the runtime's default)
  std::string profile_file;  ///< a configuration file (a graph without hosts), or ""
  std::string profile_xml;   ///< the generated configuration (a graph with hosts), or ""
  std::string profile_name;  ///< Fast DDS participant profile
  bool statistics = false;   ///< Fast DDS statistics topics (graph dds.statistics)
  std::string security_dir;  ///< DDS Security (graph dds.security, absolute), or "" (none)
};

/// The Fast DDS participant profile generated for a host.
inline constexpr const char* kHostProfileName = "pkm_host";
/// Fast DDS probes this many participant ids per peer address (a host runs a handful of nodes
/// plus pkmctl and tools); Cyclone's MaxAutoParticipantIndex is the same bound.
inline constexpr int kParticipantsPerHost = 32;

/// Fast DDS XML profiles for `self` among `hosts` (profile kHostProfileName).
std::string fastdds_profiles(const std::vector<pkm::config::HostSpec>& hosts,
                             const pkm::config::HostSpec& self);
/// Cyclone DDS XML configuration for `self` among `hosts`.
std::string cyclone_config(const std::vector<pkm::config::HostSpec>& hosts,
                           const pkm::config::HostSpec& self);

/// The configuration of node `node` of `graph`: its host's, its backend.
DdsConfig dds_config(const scenarios::Graph& graph, const scenarios::GraphNode& node);
/// The configuration of a tool (pkmctl) on `host` (nullptr: a graph without hosts) with
/// `backend` ("" : the graph's).
DdsConfig dds_config(const scenarios::Graph& graph, const pkm::config::HostSpec* host,
                     const std::string& backend);

/// A pkm-cell participant's USER_DATA ("pkm-cell;graph=G;node=N;kind=K;host=H"): who it is, for
/// discovery tools (`host` "": this machine's name). Foreign participants carry anything else.
std::string participant_user_data(const std::string& graph, const std::string& node,
                                  const std::string& kind, const std::string& host);
/// The fields of a pkm-cell USER_DATA (graph, node, kind, host); empty for a foreign one.
std::map<std::string, std::string> parse_user_data(const std::string& user_data);

/// "" when `process` may run as composed, else why not: realtime, no node of it may use Fast
/// DDS 2.9 — several of its participants in one process at different SCHED_FIFO priorities on
/// one CPU livelocked there (one of the supervisor's Fast DDS threads at 87 % of the CPU, the
/// cell never started; its lockstep composition runs). `default_is_cyclone`: what a node
/// without a `dds { backend }` gets (runtime::resolve_backend). pkm-process refuses such a
/// process, and `pkmctl launch` and `pkmctl deploy` refuse its graph before starting anything.
std::string why_not_composed(const scenarios::Graph& graph, const scenarios::GraphProcess& process,
                             bool default_is_cyclone);

}  // namespace pkm::deploy
