#include "cell_target.h"

#include <cstdlib>

#include "pkm/config/text_proto.h"
#include "pkm/deploy/security.h"

namespace pkmctl {

namespace fs = std::filesystem;

fs::path node_dir() {
  if (const char* env = std::getenv("PKM_NODE_DIR"); env && *env) return env;
  const fs::path self = fs::read_symlink("/proc/self/exe").parent_path();
  if (fs::exists(self / "pkm-plant-server")) return self;      // installed: one bindir
  return self.parent_path().parent_path() / "nodes" / "cell";  // the build tree
}

pkm::runtime::ParticipantConfig CellTarget::participant(const std::string& name) const {
  return {name,
          dds.profile_file,
          dds.profile_name,
          domain,
          prefix,
          1.0,
          pkm::runtime::parse_backend(dds.backend),
          dds.profile_xml,
          false,
          pkm::deploy::participant_user_data(graph ? graph->name() : "", name, "tool", host),
          dds.security_dir.empty()
              ? pkm::runtime::SecurityFiles{}
              : pkm::runtime::SecurityFiles::in(dds.security_dir,
                                                std::string(pkm::deploy::kOperatorIdentity))};
}

CellTarget parse_cell_target(std::vector<std::string_view>& args) {
  CellTarget t;
  std::optional<int> domain;
  std::optional<std::string> prefix, backend, graph_file, host;
  std::vector<std::string_view> rest;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string a(args[i]);
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw pkm::config::ConfigError("option " + a + " needs a value");
      return std::string(args[++i]);
    };
    if (a == "--graph")
      graph_file = value();
    else if (a == "--host")
      host = value();
    else if (a == "--domain")
      domain = std::stoi(value());
    else if (a == "--prefix")
      prefix = value();
    else if (a == "--backend")
      backend = value();
    else
      rest.push_back(args[i]);
  }
  args = rest;
  if (backend && *backend != "fastdds" && *backend != "cyclone")
    throw pkm::config::ConfigError("--backend must be fastdds or cyclone, not '" + *backend + "'");
  if (graph_file) {
    t.graph = pkm::scenarios::Graph::load(*graph_file);
    t.domain = t.graph->domain();
    t.prefix = t.graph->prefix();
    t.supervisor = t.graph->nodes_of(pkm::config::SUPERVISOR).front().name;
    const auto* h = t.graph->this_host(host.value_or(""));
    if (h) t.host = h->name();
    t.dds = pkm::deploy::dds_config(*t.graph, h, backend.value_or(""));
  } else if (host) {
    throw pkm::config::ConfigError("--host names a host of a graph: give --graph too");
  } else if (backend) {
    t.dds.backend = *backend;
  }
  if (domain) t.domain = *domain;
  if (prefix) t.prefix = *prefix;
  return t;
}

}  // namespace pkmctl
