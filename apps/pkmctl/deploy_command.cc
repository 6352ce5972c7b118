// pkmctl deploy GRAPH --out DIR: one bundle per host of a multi-host graph (deploy/bundle.h):
// its DDS configuration for both vendors, the graph and its scenario, systemd units.
#include <cstdio>
#include <string>

#include "cell_target.h"
#include "commands.h"
#include "pkm/config/text_proto.h"
#include "pkm/deploy/bundle.h"
#include "pkm/layout.h"

namespace pkmctl {

int deploy_command(const std::vector<std::string_view>& args) {
  std::string file, out;
  pkm::deploy::BundleOptions options;  // the units start the installed package's programs
  options.package_version = pkm::layout::version();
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
    else if (a == "--bin") {  // one's own programs: install.sh checks them, not the package
      options.bin_dir = std::filesystem::absolute(value()).lexically_normal();
      options.package_version.clear();
    } else if (!a.empty() && a[0] != '-' && file.empty())
      file = a;
    else
      throw pkm::config::ConfigError("unexpected argument '" + a + "' (see pkmctl deploy --help)");
  }
  if (file.empty() || out.empty())
    throw pkm::config::ConfigError(
        "expected a GRAPH file and --out DIR (see pkmctl deploy --help)");
  const auto graph = pkm::scenarios::Graph::load(file);
  const auto dirs = pkm::deploy::write_bundles(graph, out, options);
  std::printf("%s: %zu hosts, the units start %s%s\n", graph.name().c_str(), dirs.size(),
              options.bin_dir.c_str(),
              options.package_version.empty()
                  ? ""
                  : (" (Debian package pkm-cell " + options.package_version + ")").c_str());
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
