// pkmctl — the project's one command-line tool. Every command is one row of kCommands: its
// name, its usage (what `pkmctl CMD --help` prints, and its lines of `pkmctl help`) and what
// runs it; `--help`/`-h` anywhere in a command's arguments prints its usage and exits 0.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <string_view>
#include <vector>

#include "commands.h"
#include "pkm/layout.h"

namespace {

using Args = std::vector<std::string_view>;

int robots(const Args& args) {
  const bool json = !args.empty() && args.back() == "--json";
  const Args rest(args.begin(), args.end() - (json ? 1 : 0));
  if (rest.size() == 2 && rest[0] == "check") return pkmctl::robot_check_command(rest[1], json);
  if (rest.size() == 2 && rest[0] == "export" && !json)
    return pkmctl::robot_export_command(rest[1]);
  if (!rest.empty()) {
    std::fprintf(stderr,
                 "pkmctl robots: expected no argument, check FILE or export NAME (see --help)\n");
    return 2;
  }
  return pkmctl::robots_command(json);
}

struct Command {
  std::string_view name;
  const char* usage;  // indented synopsis lines, each followed by what it does
  int (*run)(const Args&);
};

constexpr Command kCommands[] = {
    {"sim",
     "  sim FILE [--json] [--csv DIR]   run a scenario file in-process (one law, or a pair "
     "compared)\n"
     "  sim --robot R --law L [--trajectory T] [--duration S] [--param NAME=V[,V…]]… [--json]\n"
     "                                  one law on one robot, on the robot's thesis trajectory\n"
     "  sim --robot R --law L --plugin LIB.so --param NAME=V…\n"
     "                                  one's own law from a plugin (controllers/plugin.h)\n"
     "  sim --list                      the shipped scenarios, robots, trajectories and laws\n"
     "  sim --markdown [FILES…]         run scenarios (default: all shipped) and print the\n"
     "                                  experiments table in Markdown (scenarios/README.md's)\n"
     "  sim --markdown --command-loss 'drop_probability: 0.02 burst_cycles: 40 burst_every_s: 2'\n"
     "                                  [FILES…]  each with and without lost commands: RMSE_T\n"
     "                                  and its ratio (exit 1 if a run faults or passes 1.5×)\n",
     pkmctl::sim_command},
    {"launch",
     "  launch GRAPH [--mode lockstep|realtime] [--domain D] [--prefix P] [--host H] [--json]\n"
     "         [--no-report]            start this host's nodes of a graph file (trajectory,\n"
     "                                  controllers, supervisor, plant_server, logger), show\n"
     "                                  progress, stop them at the end or on Ctrl-C, summarise,\n"
     "                                  and leave the run's report (pkmctl report) beside its\n"
     "                                  recording\n"
     "  launch --scenario FILE [--controller I] [options as above]\n"
     "                                  the default cell of a scenario file\n",
     pkmctl::launch_command},
    {"deploy",
     "  deploy GRAPH --out DIR [--root /opt/pkm-cell] [--bin DIR]\n"
     "                                  one bundle per host of a multi-host graph: its DDS\n"
     "                                  configuration, the graph, systemd units, install.sh;\n"
     "                                  the units start the pkm-cell package's programs\n"
     "                                  (/usr/bin, this version), or those in --bin DIR\n",
     pkmctl::deploy_command},
    {"security",
     "  security init GRAPH --out DIR [--days N] [--encrypt-loop]\n"
     "                                  the cell's PKI (openssl): identity and permissions CAs,\n"
     "                                  a certificate per node and for the operator, the signed\n"
     "                                  governance and per-identity permissions (DDS Security);\n"
     "                                  --encrypt-loop: the loop's data encrypted too, not only\n"
     "                                  signed\n",
     pkmctl::security_command},
    {"status",
     "  status [--graph G [--host H] | --domain D --prefix P] [--json] [--wait S] [--node N]\n"
     "                                  every node's state, cycle, deadline misses and events;\n"
     "                                  waits up to S s (5) for every node of the graph (or node\n"
     "                                  N alone) to report; those that do not: absent\n",
     pkmctl::status_command},
    {"stop",
     "  stop [--category 0|1|2] [--graph G [--host H] | --domain D --prefix P]\n"
     "                                  ask the supervisor for a stop (default category 1)\n",
     pkmctl::stop_command},
    {"reset",
     "  reset [--graph G [--host H] | --domain D --prefix P]\n"
     "                                  leave a fault (refused while its cause persists)\n",
     pkmctl::reset_command},
    {"swap",
     "  swap ID [--at-cycle N] [--graph G [--host H] | --domain D --prefix P]\n"
     "                                  make controller_id ID the active controller while the\n"
     "                                  robot moves (ID must run as a standby: it gets the\n"
     "                                  states), now or from cycle N on (repeatable in lockstep)\n",
     pkmctl::swap_command},
    {"move",
     "  move X Y Z [ALPHA] [--duration S | --velocity V --acceleration A --jerk J] --graph G\n"
     "       [--replace [--at-cycle N]] [--json] [--wait S] [--no-wait]\n"
     "  move --joints Q1 Q2 … [timing options as above] --graph G\n"
     "  move --file WAYPOINTS.csv [timing options as above] --graph G\n"
     "  move --cancel [--acceleration A --jerk J] --graph G\n"
     "                                  a motion for an open-ended cell (a scenario without a\n"
     "                                  trajectory): offsets from home (m, rad) or, --joints,\n"
     "                                  one position per actuator; each way-point reached at\n"
     "                                  rest; queued after the last one, or replacing it\n"
     "                                  (blended), or a smooth stop. The cell checks the path\n"
     "                                  first (refused: exit 1, why). Waits for the end: exit 0\n"
     "                                  succeeded, 1 refused, replaced, canceled or aborted (a\n"
     "                                  stop). CSV lines:\n"
     "                                  x,y,z[,alpha[,duration_s]], or a header naming the\n"
     "                                  columns: x y z alpha | q1 … q6, and t | duration_s\n",
     pkmctl::move_command},
    {"topics",
     "  topics [--graph G [--host H] | --domain D] [--backend fastdds|cyclone] [--json]\n"
     "         [--listen S]             every participant on the domain (ours: node, kind,\n"
     "                                  host; foreign ones too), its topics, types and QoS\n",
     pkmctl::topics_command},
    {"echo",
     "  echo TOPIC [--graph G [--host H] | --domain D --prefix P] [--once] [--timeout S]\n"
     "                                  decoded samples of a cell topic (state, setpoint, effort,\n"
     "                                  command, status, events, …), JSON, one per line\n",
     pkmctl::echo_command},
    {"monitor",
     "  monitor [--graph G [--host H] | --domain D --prefix P] [--once]\n"
     "                                  live dashboard of a running cell: nodes, mode, cycle\n"
     "                                  rate, deadline misses, tracking error, efforts against\n"
     "                                  their limits, newest events (q quits)\n",
     pkmctl::monitor_command},
    {"report",
     "  report RUN [RUN_B …] [--out DIR] [--json]\n"
     "                                  a page of figures from a run's recording alone (RUN: its\n"
     "                                  folder or its .mcap): tracking error, joint error, "
     "efforts\n"
     "                                  against their limits, estimates, missed commands and\n"
     "                                  deadline misses, the events marked, RMSE_T/R/J, the "
     "graph;\n"
     "                                  several runs overlaid. Default DIR: beside the first run\n"
     "                                  (RUN/report); prints where the page is (needs gnuplot)\n",
     pkmctl::report_command},
    {"recover",
     "  recover FILE.mcap [--out OUT.mcap] [--json]\n"
     "                                  the summary and indexes for a recording whose logger\n"
     "                                  was killed: every complete record kept, one cut off at\n"
     "                                  the end dropped; in place unless --out (exit 1: not an\n"
     "                                  MCAP file, or a record in it is malformed)\n",
     pkmctl::recover_command},
    {"robots",
     "  robots [--json]                 the robots (DOF, actuators, parameters, chosen geometry)\n"
     "                                  and the workspace check of every thesis trajectory\n"
     "  robots check FILE [--json]      loads one's own robot file and checks it (fields, home,\n"
     "                                  FK∘IK, mass matrix, conditioning over its workspace);\n"
     "                                  exit 1 with file:line:column and the field if refused\n"
     "  robots export NAME              prints a shipped robot's file: the start of one's own\n",
     robots},
};

const Command* find_command(std::string_view name) {
  for (const auto& c : kCommands)
    if (c.name == name) return &c;
  return nullptr;
}

void print_usage(std::FILE* out) {
  std::fputs("usage: pkmctl <command> [options]\n       pkmctl <command> --help\n\ncommands:\n",
             out);
  for (const auto& c : kCommands) std::fputs(c.usage, out);
  std::fputs(
      "  help [COMMAND]                  this text, or one command's usage\n"
      "  --version                       the version (the Debian package's)\n",
      out);
}

int print_command_usage(const Command& c) {
  std::printf("usage: pkmctl %s\n\n%s", std::string(c.name).c_str(), c.usage);
  return 0;
}

bool asks_for_help(const Args& args) {
  return std::any_of(args.begin(), args.end(),
                     [](std::string_view a) { return a == "--help" || a == "-h"; });
}

}  // namespace

int main(int argc, char** argv) {
  const Args args(argv + 1, argv + argc);
  if (args.empty()) {
    print_usage(stderr);
    return 2;
  }
  if (args[0] == "--version") {
    std::printf("pkmctl %s\n", pkm::layout::version());
    return 0;
  }
  if (args[0] == "help" || args[0] == "--help" || args[0] == "-h") {
    if (args.size() > 1)
      if (const Command* c = find_command(args[1])) return print_command_usage(*c);
    print_usage(stdout);
    return args.size() > 1 ? 2 : 0;  // `help NOT_A_COMMAND`: a usage error
  }
  const Command* command = find_command(args[0]);
  if (!command) {
    std::fprintf(stderr, "pkmctl: unknown command '%s'\n\n", std::string(args[0]).c_str());
    print_usage(stderr);
    return 2;
  }
  const Args rest(args.begin() + 1, args.end());
  if (asks_for_help(rest)) return print_command_usage(*command);
  try {
    return command->run(rest);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pkmctl %s: %s\n", std::string(args[0]).c_str(), e.what());
    return 1;
  }
}
