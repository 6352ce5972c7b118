// pkmctl deploy GRAPH --out DIR: one bundle per host of a multi-host graph (deploy/bundle.h):
// its DDS configuration for both vendors, the graph and its scenario, systemd units.
#include <cstdio>
#include <string>

#include "cell_target.h"
#include "commands.h"
#include "pkm/config/text_proto.h"
#include "pkm/deploy/bundle.h"

namespace pkmctl {

int deploy_command(const std::vector<std::string_view>& args) {
  std::string file, out;
  pkm::deploy::BundleOptions options;
  options.bin_dir = std::filesystem::absolute(node_dir()).lexically_normal();
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string a(args[i]);
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw pkm::config::ConfigError("option " + a + " needs a value");
      return std::string(args[++i]);
    };
    if (a == "--out")
      out = value();
    else if (a == "--root")
      options.root = value();
    else if (a == "--bin")
      options.bin_dir = value();
    else if (!a.empty() && a[0] != '-' && file.empty())
      file = a;
    else
      throw pkm::config::ConfigError("unexpected argument '" + a + "' (see pkmctl deploy --help)");
  }
  if (file.empty() || out.empty())
    throw pkm::config::ConfigError(
        "expected a GRAPH file and --out DIR (see pkmctl deploy --help)");
  const auto graph = pkm::scenarios::Graph::load(file);
  const auto dirs = pkm::deploy::write_bundles(graph, out, options);
  std::printf("%s: %zu hosts\n", graph.name().c_str(), dirs.size());
  for (const auto& h : graph.hosts()) {
    std::printf("  %-10s %-15s", h.name().c_str(), h.address().c_str());
    for (const auto& n : graph.nodes())
      if (n.host == h.name()) std::printf(" %s", n.name.c_str());
    std::printf("\n    %s/  (install.sh, then systemctl start %s)\n",
                (std::filesystem::path(out) / h.name()).string().c_str(),
                pkm::deploy::target_name(graph, h).c_str());
  }
  return 0;
}

}  // namespace pkmctl
