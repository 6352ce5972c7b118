#pragma once
// pkm-process's command line:
//   pkm-process --graph GRAPH --process NAME [--domain D] [--prefix P] [--record NODE=PATH]...
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "cell_node.h"

namespace pkm::host {

struct ProcessOptions {
  std::string graph, process;
  std::optional<int> domain;
  std::optional<std::string> prefix;
  std::map<std::string, std::string> record;  ///< node → its --record PATH
};

/// Parses the options; --help prints the usage and exits 0, a bad option exits 2 naming it.
ProcessOptions parse_process_options(int argc, char** argv);

/// The launches of the process's nodes, highest realtime priority first (the plant, the
/// supervisor, the controllers, then the rest): under Cyclone the first participant's threads
/// are the process's DDS threads, and they inherit its priority.
std::vector<cell::NodeLaunch> launches_of(const ProcessOptions& options,
                                          const std::shared_ptr<const scenarios::Graph>& graph);

}  // namespace pkm::host
