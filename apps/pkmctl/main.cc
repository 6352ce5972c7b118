// pkmctl — the project's one command-line tool.
#include <cstdio>
#include <exception>
#include <string>
#include <string_view>
#include <vector>

#include "commands.h"

namespace {
constexpr const char* kUsage =
    "usage: pkmctl <command> [options]\n"
    "\n"
    "commands:\n"
    "  sim FILE [--json] [--csv DIR]   run a scenario file in-process (one law, or a pair "
    "compared)\n"
    "  sim --robot R --law L [--trajectory T] [--duration S] [--param NAME=V[,V…]]… [--json]\n"
    "                                  one law on one robot, on the robot's thesis trajectory\n"
    "  sim --list                      the shipped scenarios, robots, trajectories and laws\n"
    "  sim --markdown [FILES…]         run scenarios (default: all shipped) and print the\n"
    "                                  experiments table in Markdown (the README's)\n"
    "  sim --markdown --command-loss 'drop_probability: 0.02 burst_cycles: 40 burst_every_s: 2'\n"
    "                                  [FILES…]  each with and without lost commands: RMSE_T\n"
    "                                  and its ratio (exit 1 if a run faults or passes 1.5×)\n"
    "  launch GRAPH [--mode lockstep|realtime] [--domain D] [--prefix P] [--host H] [--json]\n"
    "                                  start this host's nodes of a graph file (trajectory,\n"
    "                                  controllers, supervisor, plant_server, logger), show\n"
    "                                  progress, stop them at the end or on Ctrl-C, summarise\n"
    "  launch --scenario FILE [--controller I] [options as above]\n"
    "                                  the default cell of a scenario file\n"
    "  deploy GRAPH --out DIR [--root /opt/pkm-cell] [--bin DIR]\n"
    "                                  one bundle per host of a multi-host graph: its DDS\n"
    "                                  configuration, the graph, systemd units, install.sh\n"
    "  security init GRAPH --out DIR [--days N] [--encrypt-loop]\n"
    "                                  the cell's PKI (openssl): identity and permissions CAs,\n"
    "                                  a certificate per node and for the operator, the signed\n"
    "                                  governance and per-identity permissions (DDS Security);\n"
    "                                  --encrypt-loop: the loop's data encrypted too, not only\n"
    "                                  signed\n"
    "  status [--graph G [--host H] | --domain D --prefix P] [--json]\n"
    "                                  every node's state, cycle, deadline misses and events\n"
    "  stop [--category 0|1|2] [--graph G [--host H] | --domain D --prefix P]\n"
    "                                  ask the supervisor for a stop (default category 1)\n"
    "  reset [--graph G [--host H] | --domain D --prefix P]\n"
    "                                  leave a fault (refused while its cause persists)\n"
    "  swap ID [--at-cycle N] [--graph G [--host H] | --domain D --prefix P]\n"
    "                                  make controller_id ID the active controller while the\n"
    "                                  robot moves (ID must run as a standby: it gets the\n"
    "                                  states), now or from cycle N on (repeatable in lockstep)\n"
    "  topics [--graph G [--host H] | --domain D] [--backend fastdds|cyclone] [--json] [--listen "
    "S]\n"
    "                                  every participant on the domain (ours: node, kind, host;\n"
    "                                  foreign ones too), its topics, types and QoS (discovery)\n"
    "  echo TOPIC [--graph G [--host H] | --domain D --prefix P] [--once] [--timeout S]\n"
    "                                  decoded samples of a cell topic (state, setpoint, effort,\n"
    "                                  command, status, events, …), JSON, one per line\n"
    "  monitor [--graph G [--host H] | --domain D --prefix P] [--once]\n"
    "                                  live dashboard of a running cell: nodes, mode, cycle\n"
    "                                  rate, deadline misses, tracking error, efforts against\n"
    "                                  their limits, newest events (q quits)\n"
    "  robots [--json]                 the robots (DOF, actuators, parameters, chosen geometry)\n"
    "                                  and the workspace check of every thesis trajectory\n"
    "  help                            this text\n";
}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string_view> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "help" || args[0] == "--help" || args[0] == "-h") {
    std::fputs(kUsage, args.empty() ? stderr : stdout);
    return args.empty() ? 2 : 0;
  }
  try {
    if (args[0] == "sim") return pkmctl::sim_command({args.begin() + 1, args.end()});
    const std::vector<std::string_view> rest(args.begin() + 1, args.end());
    if (args[0] == "launch") return pkmctl::launch_command(rest);
    if (args[0] == "status") return pkmctl::status_command(rest);
    if (args[0] == "stop") return pkmctl::stop_command(rest);
    if (args[0] == "reset") return pkmctl::reset_command(rest);
    if (args[0] == "swap") return pkmctl::swap_command(rest);
    if (args[0] == "deploy") return pkmctl::deploy_command(rest);
    if (args[0] == "security") return pkmctl::security_command(rest);
    if (args[0] == "topics") return pkmctl::topics_command(rest);
    if (args[0] == "echo") return pkmctl::echo_command(rest);
    if (args[0] == "monitor") return pkmctl::monitor_command(rest);
    if (args[0] == "robots") {
      if (args.size() > 2 || (args.size() == 2 && args[1] != "--json")) {
        std::fprintf(stderr, "pkmctl robots: expected no option or --json\n");
        return 2;
      }
      return pkmctl::robots_command(args.size() == 2);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pkmctl %s: %s\n", std::string(args[0]).c_str(), e.what());
    return 1;
  }
  std::fprintf(stderr, "pkmctl: unknown command '%s'\n\n%s", std::string(args[0]).c_str(), kUsage);
  return 2;
}
