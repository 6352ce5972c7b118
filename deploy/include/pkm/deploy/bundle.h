#pragma once
// A deployment bundle: what one cell machine needs to run its part of a graph under systemd.
//
//   <host>/graph.pbtxt           the effective graph (its scenario beside it, paths relative)
//   <host>/scenario.pbtxt        (one's own robot.pbtxt and control-law plugins beside it)
//   <host>/dds/fastdds.xml       that host's DDS configuration for each vendor (what its nodes
//   <host>/dds/cyclone.xml       generate themselves; for DDS tools run on that machine)
//   <host>/systemd/pkm-<graph>-<node>.service   one per node of the host
//   <host>/systemd/pkm-<graph>-<host>.target    starts and stops them together
//   <host>/install.sh            checks the programs (the pkm-cell package of the bundle's
//                                version), copies the bundle to its root and the units to
//                                /etc/systemd ($DESTDIR/… when set, without systemctl)
//
// Restart policies by role: the logger, the trajectory and the controllers restart on failure
// (a restarted controller is a newcomer: the supervisor has declared it lost and stopped, and
// only an operator's reset brings motion back). The plant and the supervisor never restart: a
// restarted plant would begin the run again, i.e. move; when either dies the drives' watchdog has
// removed torque and latched, and the cell stays stopped until a person brings the target up.
#include <filesystem>
#include <string>
#include <vector>

#include "pkm/scenarios/graph.h"

namespace pkm::deploy {

struct BundleOptions {
  /// Where the bundle lives on the cell machine: <root>/<graph name>/ holds graph, scenario, dds.
  std::filesystem::path root = "/opt/pkm-cell";
  /// Where the node executables are on the cell machine: the Debian package's by default.
  std::filesystem::path bin_dir = "/usr/bin";
  /// The pkm-cell package version the bundle is made for (install.sh refuses any other one);
  /// empty for programs of one's own in bin_dir (install.sh checks they are there instead).
  std::string package_version;
  /// Where the logger records (one file per start of its unit: a restart never overwrites).
  std::filesystem::path state_dir = "/var/lib/pkm-cell";
};

struct BundleFile {
  std::filesystem::path path;  ///< relative to the host's bundle folder
  std::string text;            ///< its content: text, or a control-law plugin's bytes
  bool executable = false;
};

/// The SCHED_FIFO priority of a node in a realtime graph (0: none): the plant's clock first, then
/// the supervisor, the controllers, the trajectory; the logger is never real-time (it must never
/// delay the loop). The nodes apply it themselves (cell::Node) and the units carry it.
int realtime_priority(pkm::config::NodeKind kind);

/// systemd unit names.
/// The systemd service that runs `node`: its own, or its graph process's.
std::string unit_name(const scenarios::Graph& graph, const scenarios::GraphNode& node);
std::string target_name(const scenarios::Graph& graph, const pkm::config::HostSpec& host);

/// The files of `host`'s bundle.
std::vector<BundleFile> host_bundle(const scenarios::Graph& graph,
                                    const pkm::config::HostSpec& host,
                                    const BundleOptions& options);

/// Writes every host's bundle to out/<host>/; returns the folders written. ConfigError for a graph
/// without hosts (nothing says which machine runs what).
std::vector<std::filesystem::path> write_bundles(const scenarios::Graph& graph,
                                                 const std::filesystem::path& out,
                                                 const BundleOptions& options);

}  // namespace pkm::deploy
