#pragma once
// A node kind as a component: what a process runs to host one node of the graph. Its own
// executable runs one (run_alone); `pkm-process` (nodes/host) runs several in one process, each
// in its own thread with its own DDS participant, so that every topic between them stays a DDS
// topic (the vendors deliver within a process without the network).
#include "cell_node.h"

namespace pkm::cell {

struct Component {
  pkm::config::NodeKind kind;  ///< its executable: scenarios::program_name(kind)
  const char* extra_usage;     ///< its options beyond the common ones (--help)
  /// The node's life, from its start gate to its report, on a started Node; its exit code.
  int (*run)(Node& node);
};

/// The one-node executables' main: the node from the command line, run alone.
inline int run_alone(const Component& component, int argc, char** argv) {
  Node node(argc, argv, component.kind, component.extra_usage);
  return component.run(node);
}

}  // namespace pkm::cell
