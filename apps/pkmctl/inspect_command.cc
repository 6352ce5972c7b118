// pkmctl topics | echo: what a running cell looks like on the wire, for an engineer at a cell
// machine. `topics` lists every participant on the domain (ours with their node, kind and host;
// foreign ones as foreign) with its writers and readers, types and QoS, from DDS's own discovery
// (through the cell's backend, or --backend);
// `echo TOPIC` prints decoded samples (JSON, one per line) of a cell topic.
#include <chrono>
#include <cstdio>
#include <map>
#include <string>
#include <thread>

#include "cell_target.h"
#include "commands.h"
#include "pkm/config/text_proto.h"
#include "pkm/recording/cdr_json.h"
#include "pkm/recording/idl_text.h"
#include "pkm/runtime/cell_topics.h"
#include "pkm/runtime/discovery.h"
#include "pkm/runtime/endpoint.h"
#include "pkm/runtime/message_traits.h"
#include "pkm/runtime/node_loop.h"

namespace pkmctl {
namespace {

using namespace std::chrono_literals;

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) out += c;
  }
  return out + "\"";
}

std::string qos_text(const pkm::runtime::DiscoveredEndpoint& e) {
  std::string q = e.reliability + ", " + e.durability;
  char b[64];
  if (e.deadline_s > 0) {
    std::snprintf(b, sizeof b, ", deadline %g ms", e.deadline_s * 1e3);
    q += b;
  }
  if (e.liveliness_lease_s > 0) {
    std::snprintf(b, sizeof b, ", lease %g ms", e.liveliness_lease_s * 1e3);
    q += b;
  }
  return q;
}

}  // namespace

int topics_command(const std::vector<std::string_view>& arguments) {
  std::vector<std::string_view> args = arguments;
  CellTarget t = parse_cell_target(args);
  bool json = false;
  double listen_s = 2.0;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--json")
      json = true;
    else if (args[i] == "--listen" && i + 1 < args.size())
      listen_s = std::stod(std::string(args[++i]));
    else
      throw pkm::config::ConfigError("unexpected argument '" + std::string(args[i]) +
                                     "' (see pkmctl topics --help)");
  }
  pkm::runtime::Discovery discovery(t.participant("pkmctl-topics"));
  discovery.listen(std::chrono::milliseconds(static_cast<int>(listen_s * 1e3)));
  const auto participants = discovery.participants();
  const auto endpoints = discovery.endpoints();
  if (json) std::printf("{\"domain\": %d, \"participants\": [", t.domain);
  bool first = true;
  for (const auto& p : participants) {
    const auto ours = pkm::deploy::parse_user_data(p.user_data);
    if (json) {
      std::printf("%s\n  {\"guid\": \"%s\", \"vendor\": %s, \"name\": %s, \"pkm\": %s",
                  first ? "" : ",", p.guid.c_str(), json_string(p.vendor).c_str(),
                  json_string(p.name).c_str(), ours.empty() ? "false" : "true");
      for (const char* k : {"graph", "node", "kind", "host"})
        if (ours.count(k)) std::printf(", \"%s\": %s", k, json_string(ours.at(k)).c_str());
      std::printf(", \"endpoints\": [");
      bool first_e = true;
      for (const auto& e : endpoints) {
        if (e.participant_guid != p.guid) continue;
        std::printf("%s{\"%s\": %s, \"type\": %s, \"qos\": %s}", first_e ? "" : ", ",
                    e.writer ? "writes" : "reads", json_string(e.topic).c_str(),
                    json_string(e.type).c_str(), json_string(qos_text(e)).c_str());
        first_e = false;
      }
      std::printf("]}");
    } else {
      std::printf("%s %-14s %-13s host %-12s %-20s %s\n", ours.empty() ? "foreign" : "pkm-cell",
                  ours.empty() ? (p.name.empty() ? "?" : p.name.c_str()) : ours.at("node").c_str(),
                  ours.empty() ? "" : ours.at("kind").c_str(),
                  ours.count("host") ? ours.at("host").c_str() : "?", p.vendor.c_str(),
                  p.guid.c_str());
      for (const auto& e : endpoints)
        if (e.participant_guid == p.guid)
          std::printf("    %-6s %-32s %-26s %s\n", e.writer ? "writes" : "reads", e.topic.c_str(),
                      e.type.c_str(), qos_text(e).c_str());
    }
    first = false;
  }
  if (json) std::printf("\n]}\n");
  if (participants.empty()) {
    std::fprintf(stderr, "pkmctl topics: no participant on domain %d within %.1f s\n", t.domain,
                 listen_s);
    return 1;
  }
  return 0;
}

int echo_command(const std::vector<std::string_view>& arguments) {
  std::vector<std::string_view> args = arguments;
  const CellTarget t = parse_cell_target(args);
  std::string topic;
  bool once = false;
  double timeout_s = 0;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--once")
      once = true;
    else if (args[i] == "--timeout" && i + 1 < args.size())
      timeout_s = std::stod(std::string(args[++i]));
    else if (topic.empty() && !args[i].empty() && args[i][0] != '-')
      topic = args[i];
    else
      throw pkm::config::ConfigError("unexpected argument '" + std::string(args[i]) +
                                     "' (see pkmctl echo --help)");
  }
  if (topic.empty()) throw pkm::config::ConfigError("echo needs a TOPIC, e.g. pkmctl echo state");
  if (topic.rfind(t.prefix, 0) == 0) topic = topic.substr(t.prefix.size());  // a full name
  if (once && timeout_s <= 0) timeout_s = 10;
  const pkm::recording::IdlTypes types(pkm::recording::message_idl());
  pkm::runtime::Participant participant(t.participant("pkmctl-echo"));
  int status = -1;
  std::string names;
  pkm::runtime::for_each_cell_topic([&](auto type, std::string_view name, auto kind) {
    names += (names.empty() ? "" : ", ") + std::string(name);
    if (name != topic) return;
    using Msg = typename decltype(type)::type;
    pkm::runtime::Reader<Msg> reader(participant, name, kind);
    pkm::runtime::NodeLoop loop;  // after the reader: it goes first
    loop.handle_shutdown_signals();
    loop.watch(reader);
    const auto until = std::chrono::steady_clock::now() +
                       std::chrono::milliseconds(static_cast<long long>(timeout_s * 1e3));
    Msg sample;
    std::vector<std::uint8_t> bytes;
    const std::string type_name = pkm::runtime::type_name<Msg>();
    status = 1;
    while (!loop.stopped() && (timeout_s <= 0 || std::chrono::steady_clock::now() < until)) {
      loop.wait(50ms);
      (void)loop.drain_events();
      while (reader.take(sample)) {
        if (!pkm::runtime::serialize(sample, bytes)) continue;
        std::printf("%s\n", types.to_json(type_name, bytes.data(), bytes.size()).c_str());
        std::fflush(stdout);
        status = 0;
        if (once) return;
      }
    }
    if (status != 0)
      std::fprintf(stderr, "pkmctl echo: no sample on %s%s within %.1f s\n", t.prefix.c_str(),
                   topic.c_str(), timeout_s);
  });
  if (status < 0)
    throw pkm::config::ConfigError("no cell topic '" + topic + "'; expected one of: " + names);
  return status;
}

}  // namespace pkmctl
