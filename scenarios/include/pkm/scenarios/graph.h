#pragma once
// A graph file: one distributed cell (see idl/graph.proto). Loaded and validated up front with
// file:line:column errors, like a scenario; the scenario it names is loaded with it.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pkm/config/graph.pb.h"
#include "pkm/scenarios/scenario.h"

namespace pkm::scenarios {

/// A node of the graph with every default filled in.
struct GraphNode {
  std::string name;
  pkm::config::NodeKind kind = pkm::config::NODE_KIND_UNSET;
  std::string host;                    ///< "" = the launching host
  int controller = 0;                  ///< CONTROLLER: index of the scenario's controller it hosts
  std::string controller_id;           ///< CONTROLLER: id its efforts carry
  pkm::config::FaultInjection inject;  ///< CONTROLLER: a fault to inject (tests)
  int cpu = -1;                        ///< the CPU its threads are pinned to (-1: none)
  std::string backend;                 ///< "fastdds", "cyclone", or "" (the graph's)
};

/// Nodes composed into one process (graph `process` sections; nodes/host).
struct GraphProcess {
  std::string name;
  std::vector<std::string> nodes;   ///< in the graph's node order
  std::string host;                 ///< its nodes' host ("" = the launching host)
  bool inline_controllers = false;  ///< its controllers' cycles run in the plant's thread
};

/// This machine's name (gethostname): the host a node or tool without a graph host runs as.
std::string machine_name();

/// "fastdds", "cyclone", or "" for DDS_BACKEND_DEFAULT.
std::string backend_name(pkm::config::DdsBackend backend);

std::string_view to_string(pkm::config::NodeKind kind);
/// The executable that runs one node of this kind alone: "pkm-plant-server", "pkm-supervisor",
/// … (the same name in the build tree and installed, on the PATH).
const char* program_name(pkm::config::NodeKind kind);
/// The executable that hosts a graph's `process` section (nodes/host).
inline constexpr const char* kProcessProgram = "pkm-process";

class Graph {
 public:
  /// Parses and validates `path` and the scenario it names; throws ConfigError
  /// "file:line:column: what was expected".
  static Graph load(const std::filesystem::path& path);
  /// The default cell for a scenario file: one node of each kind on this host, the controller
  /// hosting the scenario's controller `controller`.
  static Graph for_scenario(const std::filesystem::path& scenario_file, int controller);

  const pkm::config::Graph& spec() const { return spec_; }
  const Scenario& scenario() const { return scenario_; }
  const std::filesystem::path& path() const { return path_; }
  std::string name() const;

  const std::vector<GraphNode>& nodes() const { return nodes_; }
  /// The node called `name`; throws ConfigError listing the graph's node names.
  const GraphNode& node(std::string_view name) const;
  /// The nodes of one kind, in file order.
  std::vector<GraphNode> nodes_of(pkm::config::NodeKind kind) const;
  /// The graph's composed processes, in file order.
  const std::vector<GraphProcess>& processes() const { return processes_; }
  /// The process hosting node `node`, or nullptr when it runs alone.
  const GraphProcess* process_of(std::string_view node) const;
  /// The process called `name`; throws ConfigError listing the graph's processes.
  const GraphProcess& process(std::string_view name) const;
  /// controller_id the supervisor forwards.
  const std::string& active_controller() const { return active_controller_; }

  bool realtime() const { return spec_.mode() == pkm::config::REALTIME; }
  int domain() const { return spec_.dds().domain(); }
  std::string prefix() const;
  std::string profile_name() const;
  std::string profile_file() const;  ///< absolute, or "" for the default
  std::string backend() const;       ///< "fastdds", "cyclone", or "" for the default
  /// The node's backend: its own, else the graph's ("" for the default).
  std::string backend_of(const GraphNode& node) const;

  /// The cell machines (graph `host` sections), in file order; empty: one host, loopback.
  const std::vector<pkm::config::HostSpec>& hosts() const { return hosts_; }
  /// The host called `name`, or nullptr (a graph without hosts has none).
  const pkm::config::HostSpec* host(std::string_view name) const;
  /// The host this process runs as: `requested` if given (ConfigError naming the graph's hosts if
  /// it is not one), else the host named like this machine, else, for a graph whose hosts are
  /// all 127.0.0.1 addresses, the first; nullptr for a graph without hosts.
  const pkm::config::HostSpec* this_host(std::string_view requested) const;
  int hold_cycles() const;
  int effort_deadline_cycles() const;
  /// supervisor.late_effort_cycles (realtime; default: the effort deadline).
  int late_effort_cycles() const;
  /// supervisor.swap_handover_s: τ of a hot swap's hand-over (default 0.05 s; 0: none).
  double swap_handover_s() const;
  /// Realtime: how long a standby that answers waits for a silent active controller before it
  /// takes over, by default (the graph does not say) kDefaultFailoverAfterS.
  static constexpr double kDefaultFailoverAfterS = 0.020;
  /// supervisor.failover_after_cycles, or kDefaultFailoverAfterS in the scenario's cycles (at
  /// least 1), at most effort_deadline_cycles (from there on the watchdog's loss fails over).
  int failover_after_cycles() const;

  /// The effective graph as text (defaults filled, paths absolute, `domain`, `prefix` and, if
  /// given, the mode overridden): what pkmctl hands to every node and keeps in the run folder.
  std::string effective_text(int domain, const std::string& prefix,
                             std::optional<pkm::config::LoopMode> mode = {}) const;

 private:
  Graph(pkm::config::Graph spec, Scenario scenario, std::filesystem::path path);
  static Graph validate(pkm::config::Graph spec, const std::filesystem::path& path,
                        const class TextProtoFile* file);
  void validate_processes(const std::filesystem::path& path, const class TextProtoFile* file);
  pkm::config::Graph spec_;
  Scenario scenario_;
  std::filesystem::path path_;
  std::vector<GraphNode> nodes_;
  std::string active_controller_;
  std::vector<pkm::config::HostSpec> hosts_;
  std::vector<GraphProcess> processes_;
};

}  // namespace pkm::scenarios
