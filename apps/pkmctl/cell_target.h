#pragma once
// How pkmctl reaches a running cell: its DDS domain and topic prefix, and the DDS configuration
// of the host pkmctl runs on (loopback for a one-host graph; the host's own for a graph with
// hosts, deploy/). One parser for every subcommand that talks to a cell.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pkm/deploy/dds_config.h"
#include "pkm/runtime/participant.h"
#include "pkm/scenarios/graph.h"

namespace pkmctl {

struct CellTarget {
  int domain = 0;
  std::string prefix = "cell/";
  pkm::deploy::DdsConfig dds{"", "", "", "pkm_loopback", false, ""};
  std::string host;  ///< the graph's host pkmctl runs as ("" without hosts)
  std::optional<pkm::scenarios::Graph> graph;
  std::string supervisor = "supervisor";

  /// pkmctl's participant on the cell, named `name`.
  pkm::runtime::ParticipantConfig participant(const std::string& name = "pkmctl") const;
};

/// Where the node executables are: $PKM_NODE_DIR, else beside pkmctl (installed), else the
/// build tree's nodes/cell.
std::filesystem::path node_dir();

/// Takes --graph G, --host H, --domain D, --prefix P and --backend fastdds|cyclone out of `args`
/// (the rest stays, in order, for the subcommand). ConfigError on a bad value.
CellTarget parse_cell_target(std::vector<std::string_view>& args);

}  // namespace pkmctl
