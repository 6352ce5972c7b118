#pragma once
// DDS Security for a graph (OMG DDS Security 1.1, builtin plugins): who may write and read which
// topic, as the documents both vendors take — the domain governance and one permissions
// document per identity. Pure text generation; the keys, certificates and signatures are
// openssl's (`pkmctl security init`, apps/pkmctl/security_command.cc).
//
// Identities: one per node of the graph (its name), and "operator" for pkmctl. The grants follow
// the loop: only the plant writes `state` and `result`; only controllers write `effort`; only the
// supervisor writes `command`, `rejections`, `resume` and `active`; only the trajectory writes
// `setpoint`; only the operator writes `request`. Every node writes its `status`, `events` and
// `reply` and reads `request`. Readers likewise: a node reads what its role needs; the logger and
// the operator read everything. Anything not granted is denied.
#include <string>
#include <string_view>
#include <vector>

#include "pkm/scenarios/graph.h"

namespace pkm::deploy {

/// The identity of pkmctl in a secured cell.
inline constexpr std::string_view kOperatorIdentity = "operator";

struct TopicGrants {
  std::string identity;  ///< node name, or kOperatorIdentity
  std::string subject;   ///< its certificate's subject, "CN=<graph>.<identity>"
  std::vector<std::string> publish, subscribe;  ///< topic names without the graph's prefix
};

/// Every identity of the graph (the nodes in file order, then the operator) and its grants.
std::vector<TopicGrants> security_grants(const scenarios::Graph& graph);

/// The certificate subject of `identity` in `graph` (RFC 4514, one RDN: no ordering to disagree
/// on).
std::string security_subject(const scenarios::Graph& graph, std::string_view identity);

/// The domain governance: the graph's domain; unauthenticated participants refused, join access
/// controlled; discovery and liveliness protected; every topic of the graph's prefix access
/// controlled for reading and writing and its submessages signed; its data encrypted (AES-GCM,
/// authenticated; requests and replies wholly encrypted) but for the loop's state, setpoint,
/// effort and command unless `encrypt_loop` (what encrypting those costs: bench/security_cost.sh);
/// every other topic access controlled, so denied to all.
std::string governance_xml(const scenarios::Graph& graph, bool encrypt_loop = false);

/// The permissions of one identity, valid from `not_before` to `not_after` (DDS Security's
/// "YYYY-MM-DDThh:mm:ss", UTC): allow its grants on the graph's domain, deny the rest.
std::string permissions_xml(const scenarios::Graph& graph, const TopicGrants& grants,
                            std::string_view not_before, std::string_view not_after);

}  // namespace pkm::deploy
