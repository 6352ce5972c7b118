#include "pkm/deploy/security.h"

#include <algorithm>
#include <sstream>

namespace pkm::deploy {
namespace {

using pkm::config::NodeKind;

// What every node does besides its role: its status, events and replies out, requests in.
const std::vector<std::string> kEveryNodePublishes = {"status", "events", "reply"};
const std::vector<std::string> kEveryNodeSubscribes = {"request"};

struct Role {
  std::vector<std::string> publish, subscribe;
};

// The loop's topics by role (what each node's process creates: plant_server/plant_topics.h,
// supervisor/node/main.cc, nodes/cell/*_main.cc). "*": every topic of the graph.
Role role_of(NodeKind kind) {
  switch (kind) {
    case pkm::config::PLANT_SERVER:
      return {{"state", "result"}, {"command", "setpoint", "resume", "status"}};
    case pkm::config::SUPERVISOR:
      return {{"command", "rejections", "resume", "active"}, {"state", "effort"}};
    case pkm::config::CONTROLLER:
      return {{"effort"}, {"state", "setpoint", "resume", "active"}};
    case pkm::config::TRAJECTORY:  // and, in an open-ended cell, the goals and the stops
      return {{"setpoint", "goal_status"}, {"status", "resume", "goal", "events"}};
    case pkm::config::LOGGER:
      return {{}, {"*"}};
    default:
      return {};
  }
}

std::vector<std::string> joined(std::vector<std::string> a, const std::vector<std::string>& b) {
  for (const auto& x : b)
    if (std::find(a.begin(), a.end(), x) == a.end()) a.push_back(x);
  return a;
}

void topics(std::ostringstream& out, const std::string& prefix,
            const std::vector<std::string>& names, const char* indent) {
  out << indent << "<topics>\n";
  for (const auto& t : names) out << indent << "  <topic>" << prefix << t << "</topic>\n";
  out << indent << "</topics>\n";
}

}  // namespace

std::string security_subject(const scenarios::Graph& graph, std::string_view identity) {
  const std::string cell = graph.name().empty() ? "pkm-cell" : graph.name();
  return "CN=" + cell + "." + std::string(identity);
}

std::vector<TopicGrants> security_grants(const scenarios::Graph& graph) {
  std::vector<TopicGrants> out;
  for (const auto& node : graph.nodes()) {
    const Role role = role_of(node.kind);
    out.push_back({node.name, security_subject(graph, node.name),
                   joined(role.publish, kEveryNodePublishes),
                   role.subscribe == std::vector<std::string>{"*"}
                       ? role.subscribe
                       : joined(role.subscribe, kEveryNodeSubscribes)});
  }
  // pkmctl: requests and goals (pkmctl move) out; everything in (status, events, the result,
  // the goals' statuses, the monitor's and echo's topics).
  out.push_back({std::string(kOperatorIdentity),
                 security_subject(graph, kOperatorIdentity),
                 {"request", "goal"},
                 {"*"}});
  return out;
}

std::string governance_xml(const scenarios::Graph& graph, bool encrypt_loop) {
  const std::string prefix = graph.prefix();
  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<!-- pkm-cell governance for graph '"
      << graph.name()
      << "' (pkmctl security init): every topic of the cell authenticated, access controlled and "
         "signed; "
      << (encrypt_loop ? "all data encrypted" : "all data but the loop's encrypted")
      << ". -->\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
         "omg_shared_ca_governance.xsd\">\n"
         "  <domain_access_rules>\n"
         "    <domain_rule>\n"
         "      <domains>\n"
         "        <id>"
      << graph.domain()
      << "</id>\n"
         "      </domains>\n"
         "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
         "      <enable_join_access_control>true</enable_join_access_control>\n"
         "      <discovery_protection_kind>SIGN</discovery_protection_kind>\n"
         "      <liveliness_protection_kind>SIGN</liveliness_protection_kind>\n"
         "      <rtps_protection_kind>NONE</rtps_protection_kind>\n"
         "      <topic_access_rules>\n";
  auto rule = [&](const std::string& expression, const char* metadata, const char* data) {
    out << "        <topic_rule>\n"
           "          <topic_expression>"
        << expression
        << "</topic_expression>\n"
           "          <enable_discovery_protection>true</enable_discovery_protection>\n"
           "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
           "          <enable_read_access_control>true</enable_read_access_control>\n"
           "          <enable_write_access_control>true</enable_write_access_control>\n"
           "          <metadata_protection_kind>"
        << metadata
        << "</metadata_protection_kind>\n"
           "          <data_protection_kind>"
        << data
        << "</data_protection_kind>\n"
           "        </topic_rule>\n";
  };
  // The first rule that matches a topic applies. The operator's requests and the nodes' replies:
  // all encrypted (rare and small). The loop's four topics: submessages signed — a reader
  // accepts a sample only from a writer whose permissions it checked, and only unaltered — but
  // their data (joint states, efforts, references) in the clear unless `encrypt_loop`: encrypting
  // it too cost the main job's loop another 10–15 % of CPU per realtime cycle on Cyclone and 16 %
  // of its lockstep rate on Fast DDS, on top of the signatures (bench/security_cost.sh,
  // deploy/dds/README.md). Data SIGN (without the submessage
  // signature) does not work on Debian 12's Fast DDS 2.9: its readers fail "Error decoding
  // encoded payload" on every sample. Every other topic of the cell: signed and encrypted (AES-GCM
  // authenticates as it encrypts). Any other topic: access controlled too, so that nothing is
  // granted by default.
  rule(prefix + "request", "ENCRYPT", "ENCRYPT");
  rule(prefix + "reply", "ENCRYPT", "ENCRYPT");
  for (const char* loop_topic : {"state", "setpoint", "effort", "command"})
    rule(prefix + loop_topic, "SIGN", encrypt_loop ? "ENCRYPT" : "NONE");
  rule(prefix + "*", "SIGN", "ENCRYPT");
  rule("*", "SIGN", "ENCRYPT");
  out << "      </topic_access_rules>\n"
         "    </domain_rule>\n"
         "  </domain_access_rules>\n"
         "</dds>\n";
  return out.str();
}

std::string permissions_xml(const scenarios::Graph& graph, const TopicGrants& grants,
                            std::string_view not_before, std::string_view not_after) {
  const std::string prefix = graph.prefix();
  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<!-- pkm-cell permissions of '"
      << grants.identity << "' in graph '" << graph.name()
      << "' (pkmctl security init) -->\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
         "omg_shared_ca_permissions.xsd\">\n"
         "  <permissions>\n"
         "    <grant name=\""
      << grants.identity
      << "\">\n"
         "      <subject_name>"
      << grants.subject
      << "</subject_name>\n"
         "      <validity>\n"
         "        <not_before>"
      << not_before
      << "</not_before>\n"
         "        <not_after>"
      << not_after
      << "</not_after>\n"
         "      </validity>\n"
         "      <allow_rule>\n"
         "        <domains>\n"
         "          <id>"
      << graph.domain()
      << "</id>\n"
         "        </domains>\n";
  if (!grants.publish.empty()) {
    out << "        <publish>\n";
    topics(out, prefix, grants.publish, "          ");
    out << "        </publish>\n";
  }
  if (!grants.subscribe.empty()) {
    out << "        <subscribe>\n";
    topics(out, prefix, grants.subscribe, "          ");
    out << "        </subscribe>\n";
  }
  out << "      </allow_rule>\n"
         "      <default>DENY</default>\n"
         "    </grant>\n"
         "  </permissions>\n"
         "</dds>\n";
  return out.str();
}

}  // namespace pkm::deploy
