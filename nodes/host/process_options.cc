#include "process_options.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "pkm/deploy/bundle.h"
#include "pkm/deploy/dds_config.h"
#include "pkm/layout.h"
#include "pkm/runtime/participant.h"

namespace pkm::host {
namespace {
constexpr const char* kUsage =
    "usage: pkm-process --graph GRAPH --process NAME [--domain D] [--prefix P] "
    "[--record NODE=PATH]...";

[[noreturn]] void bad(const std::string& what) {
  std::fprintf(stderr, "pkm-process: %s (%s)\n", what.c_str(), kUsage);
  std::exit(2);
}
}  // namespace

ProcessOptions parse_process_options(int argc, char** argv) {
  ProcessOptions o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf("%s\n", kUsage);
      std::exit(0);
    }
    if (a == "--version") {
      std::printf("%s %s\n", pkm::scenarios::kProcessProgram, pkm::layout::version());
      std::exit(0);
    }
    if (i + 1 >= argc) bad("option " + a + " needs a value");
    const std::string v = argv[++i];
    if (a == "--graph") {
      o.graph = v;
    } else if (a == "--process") {
      o.process = v;
    } else if (a == "--domain") {
      char* end = nullptr;
      o.domain = static_cast<int>(std::strtol(v.c_str(), &end, 10));
      if (v.empty() || *end) bad("--domain expects an integer, not '" + v + "'");
    } else if (a == "--prefix") {
      o.prefix = v;
    } else if (a == "--record") {
      const auto eq = v.find('=');
      if (eq == std::string::npos || eq == 0) bad("--record expects NODE=PATH, not '" + v + "'");
      o.record[v.substr(0, eq)] = v.substr(eq + 1);
    } else {
      bad("unknown option " + a);
    }
  }
  if (o.graph.empty() || o.process.empty()) bad("--graph and --process are required");
  return o;
}

std::vector<cell::NodeLaunch> launches_of(const ProcessOptions& options,
                                          const std::shared_ptr<const scenarios::Graph>& graph) {
  const auto& process = graph->process(options.process);
  const bool cyclone =
      runtime::resolve_backend(runtime::DdsBackend::kDefault) == runtime::DdsBackend::kCyclone;
  if (const auto why = deploy::why_not_composed(*graph, process, cyclone); !why.empty())
    throw config::ConfigError(options.graph + ": " + why);
  for (const auto& [node, path] : options.record)
    if (std::find(process.nodes.begin(), process.nodes.end(), node) == process.nodes.end())
      throw config::ConfigError("--record " + node + "=…: process '" + process.name +
                                "' has no node '" + node + "'");
  std::vector<cell::NodeLaunch> launches;
  for (const auto& name : process.nodes) {
    cell::NodeLaunch l;
    l.options.graph = options.graph;
    l.options.node = name;
    l.options.domain = options.domain;
    l.options.prefix = options.prefix;
    if (const auto it = options.record.find(name); it != options.record.end())
      l.options.record = it->second;
    l.graph = graph;
    l.composed = true;
    launches.push_back(std::move(l));
  }
  auto priority = [&](const cell::NodeLaunch& l) {
    return deploy::realtime_priority(graph->node(l.options.node).kind);
  };
  std::stable_sort(launches.begin(), launches.end(),
                   [&](const auto& a, const auto& b) { return priority(a) > priority(b); });
  return launches;
}

}  // namespace pkm::host
