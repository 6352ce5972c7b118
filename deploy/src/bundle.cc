#include "pkm/deploy/bundle.h"

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include "pkm/config/text_proto.h"
#include "pkm/deploy/dds_config.h"

namespace pkm::deploy {
namespace fs = std::filesystem;

int realtime_priority(pkm::config::NodeKind kind) {
  switch (kind) {
    case pkm::config::PLANT_SERVER:
      return 80;
    case pkm::config::SUPERVISOR:
      return 75;
    case pkm::config::CONTROLLER:
      return 70;
    case pkm::config::TRAJECTORY:
      return 60;
    default:
      return 0;
  }
}

std::string unit_name(const scenarios::Graph& graph, const scenarios::GraphNode& node) {
  const auto* process = graph.process_of(node.name);
  return "pkm-" + graph.name() + "-" + (process ? process->name : node.name) + ".service";
}
std::string target_name(const scenarios::Graph& graph, const pkm::config::HostSpec& host) {
  return "pkm-" + graph.name() + "-" + host.name() + ".target";
}

namespace {

std::string read_file(const fs::path& p) {  // text, or a plugin's bytes
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The bundle's scenario and what travels with it: one's own robot as robot.pbtxt, each
// control-law plugin under its file name; the scenario names them so, found beside it (a bare
// plugin name is looked for beside the scenario first). Unchanged text when nothing travels.
std::vector<BundleFile> bundled_scenario(const scenarios::Graph& graph, const fs::path& scenario) {
  const auto& loaded = graph.scenario().spec();  // its plugin paths resolved at load
  std::vector<BundleFile> files{{"scenario.pbtxt", read_file(scenario)}};
  pkm::config::Scenario spec;
  (void)config::TextProtoFile(scenario, spec);
  std::string beside;
  if (!loaded.robot_file().empty()) {
    spec.clear_robot();
    spec.set_robot_file("robot.pbtxt");
    files.push_back({"robot.pbtxt", read_file(loaded.robot_file())});
    beside = "its robot (robot.pbtxt)";
  }
  for (int i = 0; i < spec.controller_size(); ++i) {
    if (loaded.controller(i).plugin().empty()) continue;
    const fs::path plugin = loaded.controller(i).plugin();
    const std::string name = plugin.filename().string(), bytes = read_file(plugin);
    const auto same = std::find_if(files.begin(), files.end(),
                                   [&](const BundleFile& f) { return f.path == name; });
    if (same == files.end())
      files.push_back({name, bytes});
    else if (same->text != bytes)
      throw config::ConfigError(scenario.string() + ": two plugins named " + name +
                                " (a bundle holds them side by side): rename one");
    spec.mutable_controller(i)->set_plugin(name);
    beside += (beside.empty() ? "" : ", ") + std::string("plugin ") + name;
  }
  if (beside.empty()) return files;
  std::string text;
  google::protobuf::TextFormat::PrintToString(spec, &text);
  files.front().text = "# " + scenario.string() + ", with " + beside + " beside it\n" + text;
  return files;
}

bool may_restart(pkm::config::NodeKind kind) {
  return kind == pkm::config::LOGGER || kind == pkm::config::TRAJECTORY ||
         kind == pkm::config::CONTROLLER;
}

// What one systemd service runs: a node alone (its own executable), or a graph `process`
// hosting several (pkm-process, each node setting its own thread's priority and CPU).
struct Service {
  std::string name, program, what;
  std::vector<scenarios::GraphNode> nodes;
  bool composed = false;
};

std::vector<Service> services_of(const scenarios::Graph& graph, const pkm::config::HostSpec& host) {
  std::vector<Service> out;
  for (const auto& n : graph.nodes()) {
    if (n.host != host.name()) continue;
    if (const auto* p = graph.process_of(n.name)) {
      if (p->nodes.front() != n.name) continue;  // once per process
      Service s{p->name, scenarios::kProcessProgram, "process '" + p->name + "' (", {}, true};
      for (const auto& name : p->nodes) {
        s.nodes.push_back(graph.node(name));
        s.what += (s.nodes.size() > 1 ? ", " : "") + name;
      }
      s.what += ")";
      out.push_back(s);
    } else {
      const std::string kind(scenarios::to_string(n.kind));
      out.push_back(
          {n.name, scenarios::program_name(n.kind), kind + " '" + n.name + "'", {n}, false});
    }
  }
  return out;
}

bool drives_the_robot(const Service& s) {  // hosts the plant or the supervisor
  return std::any_of(s.nodes.begin(), s.nodes.end(), [](const scenarios::GraphNode& n) {
    return n.kind == pkm::config::PLANT_SERVER || n.kind == pkm::config::SUPERVISOR;
  });
}

std::string service_name(const scenarios::Graph& graph, const Service& s);

// The drive loop's units start after this host's other units, so that they stop before them
// (systemd stops in reverse order): the robot comes to rest — a category 1 stop, recorded by a
// logger still running — before anything else ends.
std::string stop_order(const scenarios::Graph& graph, const pkm::config::HostSpec& host,
                       const Service& service) {
  if (!drives_the_robot(service)) return {};
  std::string after;
  for (const auto& other : services_of(graph, host))
    if (!drives_the_robot(other)) after += " " + service_name(graph, other);
  return after.empty() ? std::string() : "After=" + after.substr(1) + "\n";
}

std::string service_unit(const scenarios::Graph& graph, const pkm::config::HostSpec& host,
                         const Service& service, const BundleOptions& o) {
  const fs::path root = o.root / graph.name();
  std::ostringstream u;
  u << "# Generated by `pkmctl deploy` from " << graph.path().filename().string() << ".\n"
    << "[Unit]\n"
    << "Description=pkm-cell " << graph.name() << ": " << service.what << " on host " << host.name()
    << "\n"
    << "PartOf=" << target_name(graph, host) << "\n"
    << "Wants=network-online.target\n"
    << "After=network-online.target\n"
    << stop_order(graph, host, service);
  if (!host.interface().empty()) {
    // The cell network's interface: without it the node's DDS configuration has no address.
    const std::string device = "sys-subsystem-net-devices-" + host.interface() + ".device";
    u << "BindsTo=" << device << "\nAfter=" << device << "\n";
  }
  u << "\n[Service]\nType=simple\n"
    << "WorkingDirectory=" << root.string() << "\n";
  std::string exec = (o.bin_dir / service.program).string() + " --graph " +
                     (root / "graph.pbtxt").string() +
                     (service.composed ? " --process " : " --node ") + service.name;
  int priority = 0;
  bool restart = true;
  for (const auto& node : service.nodes) {
    if (node.kind == pkm::config::LOGGER) {
      // One recording per start of the unit ($INVOCATION_ID): a restart never truncates one.
      u << "StateDirectory=pkm-cell/" << graph.name() << "\n";
      exec += " --record " + (service.composed ? node.name + "=" : std::string()) +
              (o.state_dir / graph.name()).string() + "/run-${INVOCATION_ID}.mcap";
    }
    priority = std::max(priority, graph.realtime() ? realtime_priority(node.kind) : 0);
    restart = restart && may_restart(node.kind);
  }
  u << "ExecStart=" << exec << "\n";
  const auto& lone = service.nodes.front();
  if (!service.composed && lone.cpu >= 0) u << "CPUAffinity=" << lone.cpu << "\n";
  if (priority > 0 && !service.composed)
    u << "CPUSchedulingPolicy=fifo\nCPUSchedulingPriority=" << priority << "\n";
  if (priority > 0)  // a composed process's threads set their own (nodes/host/README.md)
    u << "LimitRTPRIO=" << priority << "\n";
  u << "LimitMEMLOCK=infinity\n";
  if (restart) {
    u << "Restart=on-failure\nRestartSec=1\n";
  } else {
    u << "# Never restarted: a new plant would begin the run again (motion); a dead supervisor's\n"
      << "# drives have latched torque off. The cell stays stopped until a person restarts it.\n"
      << "Restart=no\n";
  }
  // SIGTERM is a node's orderly end (it says so in its log and status); the drive loop's brings
  // the robot to rest first, within runtime::NodeLoop::kShutdownGrace (10 s).
  u << "KillSignal=SIGTERM\nTimeoutStopSec=" << (drives_the_robot(service) ? 15 : 10) << "\n"
    << "\n[Install]\nWantedBy=" << target_name(graph, host) << "\n";
  return u.str();
}

std::string service_name(const scenarios::Graph& graph, const Service& s) {
  return unit_name(graph, s.nodes.front());
}

std::string target_unit(const scenarios::Graph& graph, const pkm::config::HostSpec& host) {
  std::ostringstream u;
  u << "# Generated by `pkmctl deploy` from " << graph.path().filename().string() << ".\n"
    << "[Unit]\nDescription=pkm-cell " << graph.name() << ": the nodes of host " << host.name()
    << " (" << host.address() << ")\n";
  std::string wants;
  for (const auto& s : services_of(graph, host)) wants += " " + service_name(graph, s);
  u << "Wants=" << wants.substr(1) << "\nAfter=network-online.target\n"
    << "\n[Install]\nWantedBy=multi-user.target\n";
  return u.str();
}

// The programs the units start are there before anything is copied: the pkm-cell package of the
// bundle's version (dpkg's own record of it, the machine's at $dest), or one's own programs in
// --bin.
std::string program_check(const scenarios::Graph& graph, const pkm::config::HostSpec& host,
                          const BundleOptions& o) {
  std::ostringstream s;
  if (!o.package_version.empty()) {
    const std::string& need = o.package_version;
    s << "need=" << need << "\n"
      << "have=$(dpkg-query --root=\"${dest:-/}\" -W -f='${Status} ${Version}' "
         "pkm-cell 2>/dev/null || true)\n"
      << "case \"$have\" in\n"
      << "  \"install ok installed $need\") ;;\n"
      << "  \"install ok installed \"*)\n"
      << "    echo \"install.sh: this bundle was made for pkm-cell $need, but pkm-cell ${have##* }"
         " is installed: install pkm-cell $need, or make the bundle again with the installed"
         " version's pkmctl deploy\" >&2\n    exit 1 ;;\n"
      << "  *)\n"
      << "    echo \"install.sh: this bundle needs the Debian package pkm-cell $need, which is not"
         " installed: apt install ./pkm-cell_${need}_*.deb first\" >&2\n    exit 1 ;;\n"
      << "esac\n";
  }
  std::set<std::string> programs;
  for (const auto& service : services_of(graph, host))
    programs.insert((o.bin_dir / service.program).string());
  s << "for program in";
  for (const auto& p : programs) s << " " << p;
  s << "; do\n  [ -x \"$dest$program\" ] ||\n"
       "    { echo \"install.sh: $program is missing (the units start it)\" >&2; exit 1; }\ndone\n";
  return s.str();
}

std::string install_script(const scenarios::Graph& graph, const pkm::config::HostSpec& host,
                           const BundleOptions& o, const std::vector<BundleFile>& files) {
  const fs::path root = o.root / graph.name();
  std::string copied;  // the bundle's own files: graph, scenario, one's own robot, dds/
  for (const auto& f : files)
    if (f.path.parent_path().empty() && f.path != "install.sh") copied += f.path.string() + " ";
  std::ostringstream s;
  s << "#!/bin/sh\n"
    << "# Installs host " << host.name() << "'s part of cell " << graph.name()
    << " (run as root on that machine, from this folder), then:\n"
    << "#   systemctl start " << target_name(graph, host) << "\n"
    << "# DESTDIR=DIR install.sh: into the machine whose root is DIR (its programs, its dpkg\n"
    << "# database, its /etc), systemd left alone.\n"
    << "set -eu\ncd \"$(dirname \"$0\")\"\ndest=${DESTDIR:-}\n"
    << program_check(graph, host, o) << "mkdir -p \"$dest" << root.string()
    << "\" \"$dest/etc/systemd/system\"\n"
    << "cp -r " << copied << "dds \"$dest" << root.string() << "/\"\n"
    << "cp systemd/* \"$dest/etc/systemd/system/\"\n"
    << "[ -n \"$dest\" ] && exit 0\n"
    << "systemctl daemon-reload\n"
    << "systemctl enable " << target_name(graph, host) << "\n";
  return s.str();
}

}  // namespace

std::vector<BundleFile> host_bundle(const scenarios::Graph& graph,
                                    const pkm::config::HostSpec& host,
                                    const BundleOptions& options) {
  std::vector<BundleFile> files;
  // The effective graph, its scenario beside it: the bundle stands alone on the machine.
  pkm::config::Graph spec;
  const config::TextProtoFile parsed(graph.path().string(),
                                     graph.effective_text(graph.domain(), graph.prefix()), spec);
  const fs::path scenario = spec.scenario_file();
  spec.set_scenario_file("scenario.pbtxt");
  // One's own robot (the scenario's robot_file, or the graph's in its place) and the plugins
  // travel with the scenario (bundled_scenario).
  spec.clear_robot_file();
  std::string text;
  google::protobuf::TextFormat::PrintToString(spec, &text);
  files.push_back({"graph.pbtxt", "# Host " + host.name() + "'s bundle of " +
                                      graph.path().string() + "\n" + text});
  for (auto& f : bundled_scenario(graph, scenario)) files.push_back(std::move(f));
  files.push_back({"dds/fastdds.xml", fastdds_profiles(graph.hosts(), host)});
  files.push_back({"dds/cyclone.xml", cyclone_config(graph.hosts(), host)});
  for (const auto& service : services_of(graph, host))
    files.push_back(
        {"systemd/" + service_name(graph, service), service_unit(graph, host, service, options)});
  files.push_back({"systemd/" + target_name(graph, host), target_unit(graph, host)});
  files.push_back({"install.sh", install_script(graph, host, options, files), true});
  return files;
}

std::vector<fs::path> write_bundles(const scenarios::Graph& graph, const fs::path& out,
                                    const BundleOptions& options) {
  if (graph.hosts().empty())
    throw config::ConfigError(graph.path().string() +
                              ": no host sections: a deployment needs to know which machine "
                              "runs which node (host { name address } and node { host })");
  // With hosts every node's backend is explicit (dds_config resolves it): no default is used.
  for (const auto& p : graph.processes())
    if (const auto why = why_not_composed(graph, p, false); !why.empty())
      throw config::ConfigError(graph.path().string() + ": " + why);
  std::vector<fs::path> dirs;
  for (const auto& h : graph.hosts()) {
    const fs::path dir = out / h.name();
    for (const auto& f : host_bundle(graph, h, options)) {
      fs::create_directories((dir / f.path).parent_path());
      std::ofstream(dir / f.path, std::ios::binary) << f.text;
      if (f.executable)
        fs::permissions(dir / f.path,
                        fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                        fs::perm_options::add);
    }
    dirs.push_back(dir);
  }
  return dirs;
}

}  // namespace pkm::deploy
