// deploy/: a multi-host graph's validation, each host's generated DDS configuration (only the
// graph's addresses, its own as the only interface), and its systemd bundle (restart policies by
// role, real-time settings, `systemd-analyze verify`).
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <regex>
#include <set>

#include <gtest/gtest.h>

#include "pkm/config/text_proto.h"
#include "pkm/deploy/bundle.h"
#include "pkm/deploy/dds_config.h"
#include "pkm/deploy/security.h"
#include "pkm/robots/robot_file.h"

namespace {

namespace fs = std::filesystem;
using pkm::config::ConfigError;
using pkm::scenarios::Graph;
const std::string kData = PKM_TEST_DATA_DIR;

std::string run(const std::string& command) {
  std::string out;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  char buf[512];
  while (pipe && fgets(buf, sizeof buf, pipe)) out += buf;
  if (pipe) out += "\n(exit " + std::to_string(WEXITSTATUS(pclose(pipe))) + ")";
  return out;
}

// Every IPv4 address a text names.
std::set<std::string> addresses_in(const std::string& text) {
  std::set<std::string> out;
  const std::regex ip(R"((\d+\.\d+\.\d+\.\d+))");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), ip); it != std::sregex_iterator();
       ++it)
    out.insert((*it)[1]);
  return out;
}

// A folder of this process's own: CTest runs this file's tests as concurrent processes, which
// once shared one file here and read each other's graphs (25 of 60 pairs failed side by side).
std::string error_of(const std::string& graph_text) {
  const std::string dir = ::testing::TempDir() + "/deploy_test_" + std::to_string(getpid());
  fs::create_directories(dir);
  const std::string path = dir + "/deploy_bad_graph.pbtxt";
  std::ofstream(path) << "scenario_file: \"" << kData << "/small_delta.pbtxt\"\n" << graph_text;
  try {
    (void)Graph::load(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(MultiHostGraph, EveryNodeNamesOneOfTheHosts) {
  const auto g = Graph::load(kData + "/three_hosts_delta.pbtxt");
  ASSERT_EQ(g.hosts().size(), 3u);
  EXPECT_EQ(g.host("b")->address(), "10.77.0.2");
  EXPECT_EQ(g.host("d"), nullptr);
  EXPECT_EQ(g.node("ctrl.ct").host, "b");
  EXPECT_EQ(g.backend_of(g.node("ctrl.ct")), "fastdds");
  EXPECT_EQ(g.backend_of(g.node("plant")), g.backend());
  EXPECT_EQ(g.this_host("c")->name(), "c");
  EXPECT_THROW((void)g.this_host("d"), ConfigError);
  // The effective graph keeps the hosts and each node's backend.
  const std::string path = ::testing::TempDir() + "/three_hosts_effective.pbtxt";
  std::ofstream(path) << g.effective_text(9, "x/");
  const auto again = Graph::load(path);
  EXPECT_EQ(again.hosts().size(), 3u);
  EXPECT_EQ(again.node("ctrl.ct").backend, "fastdds");
  EXPECT_EQ(again.node("logger").host, "c");
}

// `graph_text`'s error is at `line` of the file (the scenario line is line 1) and says `what`.
void expect_error(const std::string& graph_text, int line, const std::string& what) {
  const std::string e = error_of(graph_text);
  const std::regex at("deploy_bad_graph\\.pbtxt:" + std::to_string(line) + ":[0-9]+: ");
  EXPECT_TRUE(std::regex_search(e, at)) << e;
  EXPECT_NE(e.find(what), std::string::npos) << e;
}

TEST(MultiHostGraph, MalformedHostsSayWhereAndWhat) {
  const std::string hosts =
      "host { name: \"a\" address: \"10.0.0.1\" }\nhost { name: \"b\" address: \"10.0.0.2\" }\n";
  const std::string nodes =
      "node { kind: TRAJECTORY host: \"a\" }\nnode { kind: CONTROLLER host: \"b\" }\n"
      "node { kind: SUPERVISOR host: \"a\" }\nnode { kind: LOGGER host: \"a\" }\n";
  expect_error(hosts + nodes + "node { kind: PLANT_SERVER host: \"z\" }", 8,
               "no host 'z' in the graph (a graph with hosts places every node); expected one "
               "of: a, b");
  expect_error(hosts + nodes + "node { kind: PLANT_SERVER }", 8, "expected the node's host");
  expect_error("host { name: \"a\" address: \"10.0.0.300\" }", 2,
               "expected the host's IPv4 address");
  expect_error(hosts + "host { name: \"c\" address: \"10.0.0.2\" }", 4,
               "address 10.0.0.2 is used by another host");
  expect_error(hosts + "host { name: \"a\" address: \"10.0.0.3\" }", 4,
               "host name 'a' is used twice");
  expect_error(hosts +
                   "node { kind: TRAJECTORY host: \"a\" }\nnode { kind: CONTROLLER host: \"b\" }\n"
                   "node { kind: SUPERVISOR host: \"b\" }\nnode { kind: LOGGER host: \"a\" }\n"
                   "node { kind: PLANT_SERVER host: \"a\" }",
               6, "the supervisor runs on the plant_server's host ('a')");
  const std::string own_profile = "dds { profile_file: \"" + kData + "/small_delta.pbtxt\" }\n";
  expect_error(own_profile + hosts, 2, "drop profile_file");
}

// Each host's configuration names only the graph's addresses, its own as the one interface it
// sends from, every host as a discovery peer; multicast stays off.
TEST(HostDdsConfig, OnlyTheGraphsAddressesItsOwnInterfaceAndNoMulticast) {
  const auto g = Graph::load(kData + "/three_hosts_delta.pbtxt");
  const std::set<std::string> all = {"10.77.0.1", "10.77.0.2", "10.77.0.3"};
  for (const auto& h : g.hosts()) {
    SCOPED_TRACE(h.name());
    const std::string f = pkm::deploy::fastdds_profiles(g.hosts(), h);
    const std::string c = pkm::deploy::cyclone_config(g.hosts(), h);
    EXPECT_EQ(addresses_in(f), all);
    EXPECT_EQ(addresses_in(c), all);
    EXPECT_NE(f.find("<interfaceWhiteList><address>" + h.address() + "</address>"),
              std::string::npos);
    EXPECT_NE(f.find("<useBuiltinTransports>false</useBuiltinTransports>"), std::string::npos);
    EXPECT_EQ(f.find("SHM"), std::string::npos);
    EXPECT_EQ(f.find("ulticastLocatorList"), std::string::npos);  // no multicast locator
    EXPECT_NE(c.find("<NetworkInterface address=\"" + h.address() + "\"/>"), std::string::npos);
    EXPECT_NE(c.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
    for (const auto& peer : all)
      EXPECT_NE(c.find("<Peer Address=\"" + peer + "\"/>"), std::string::npos);
    // What a node of that host gets: generated text for its own backend.
    for (const auto& n : g.nodes()) {
      if (n.host != h.name()) continue;
      const auto d = pkm::deploy::dds_config(g, n);
      EXPECT_TRUE(d.profile_file.empty());
      EXPECT_EQ(d.profile_xml, d.backend == "cyclone" ? c : f) << n.name;
    }
  }
  // Without hosts: the loopback file of the graph (or the runtime's default).
  const auto one = Graph::load(kData + "/small_delta_cell.pbtxt");
  const auto d = pkm::deploy::dds_config(one, one.node("plant"));
  EXPECT_TRUE(d.profile_xml.empty());
  EXPECT_EQ(d.profile_name, "pkm_loopback");
}

TEST(ParticipantUserData, SaysWhoItIsAndForeignOnesSayNothing) {
  const auto u = pkm::deploy::participant_user_data("g", "ctrl.ct", "controller", "b");
  const auto f = pkm::deploy::parse_user_data(u);
  EXPECT_EQ(f.at("graph"), "g");
  EXPECT_EQ(f.at("node"), "ctrl.ct");
  EXPECT_EQ(f.at("kind"), "controller");
  EXPECT_EQ(f.at("host"), "b");
  EXPECT_TRUE(pkm::deploy::parse_user_data("").empty());
  EXPECT_TRUE(pkm::deploy::parse_user_data("rviz;node=x").empty());
}

std::string file_text(const std::vector<pkm::deploy::BundleFile>& files, const std::string& path) {
  for (const auto& f : files)
    if (f.path == path) return f.text;
  ADD_FAILURE() << "no " << path << " in the bundle";
  return {};
}

std::string file_text_of(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Bundle, RestartPoliciesFitEachRoleAndRealtimeNodesGetTheirScheduling) {
  const auto g = Graph::load(kData + "/three_hosts_delta.pbtxt");
  const pkm::deploy::BundleOptions o;
  const auto a = pkm::deploy::host_bundle(g, *g.host("a"), o);
  const std::string plant = file_text(a, "systemd/pkm-three_hosts_delta-plant.service");
  EXPECT_NE(plant.find("Restart=no"), std::string::npos);
  EXPECT_NE(plant.find("ExecStart=/usr/bin/pkm-plant-server --graph "
                       "/opt/pkm-cell/three_hosts_delta/graph.pbtxt --node plant\n"),
            std::string::npos)
      << plant;
  EXPECT_NE(plant.find("CPUAffinity=1\n"), std::string::npos);
  EXPECT_NE(plant.find("CPUSchedulingPolicy=fifo\nCPUSchedulingPriority=80\n"), std::string::npos);
  EXPECT_NE(plant.find("LimitMEMLOCK=infinity"), std::string::npos);
  EXPECT_NE(plant.find("BindsTo=sys-subsystem-net-devices-cell0.device"), std::string::npos);
  EXPECT_NE(file_text(a, "systemd/pkm-three_hosts_delta-supervisor.service").find("Restart=no"),
            std::string::npos);
  const std::string target = file_text(a, "systemd/pkm-three_hosts_delta-a.target");
  EXPECT_NE(target.find("Wants=pkm-three_hosts_delta-plant.service "
                        "pkm-three_hosts_delta-supervisor.service\n"),
            std::string::npos)
      << target;
  const auto c = pkm::deploy::host_bundle(g, *g.host("c"), o);
  const std::string logger = file_text(c, "systemd/pkm-three_hosts_delta-logger.service");
  EXPECT_NE(logger.find("Restart=on-failure"), std::string::npos);
  EXPECT_EQ(logger.find("CPUSchedulingPolicy"), std::string::npos) << "a logger is never RT";
  EXPECT_NE(logger.find("run-${INVOCATION_ID}.mcap"), std::string::npos);
  EXPECT_NE(
      file_text(c, "systemd/pkm-three_hosts_delta-trajectory.service").find("Restart=on-failure"),
      std::string::npos);
  // The bundle's graph stands alone: its scenario beside it, its hosts, this host's nodes.
  const std::string dir = ::testing::TempDir() + "/bundle_graph";
  fs::create_directories(dir);
  std::ofstream(dir + "/graph.pbtxt") << file_text(c, "graph.pbtxt");
  std::ofstream(dir + "/scenario.pbtxt") << file_text(c, "scenario.pbtxt");
  const auto loaded = Graph::load(dir + "/graph.pbtxt");
  EXPECT_EQ(loaded.hosts().size(), 3u);
  EXPECT_EQ(loaded.name(), "three_hosts_delta");
  EXPECT_EQ(loaded.scenario().spec().name(), g.scenario().spec().name());
}

// Issue 29: a graph that runs one's own robot (its robot_file, in place of the scenario's) ships
// the robot file in every host's bundle, and the bundle's graph loads that robot from it alone.
TEST(Bundle, OnesOwnRobotTravelsInTheBundle) {
  const std::string dir = ::testing::TempDir() + "/own_robot_" + std::to_string(getpid());
  fs::create_directories(dir + "/bundle");
  const std::string path = dir + "/graph.pbtxt";
  std::string text = file_text_of(kData + "/three_hosts_delta.pbtxt");
  const std::string scenario_line = "scenario_file: \"small_delta.pbtxt\"";
  text.replace(text.find(scenario_line), scenario_line.size(),
               "scenario_file: \"" + kData + "/small_delta.pbtxt\"\nrobot_file: \"" + kData +
                   "/my_delta_robot.pbtxt\"");
  std::ofstream(path) << text;
  const auto g = Graph::load(path);
  ASSERT_EQ(g.scenario().robot_name(), "my_delta");
  const auto b = pkm::deploy::host_bundle(g, *g.host("b"), {});
  EXPECT_EQ(file_text(b, "robot.pbtxt"), file_text_of(kData + "/my_delta_robot.pbtxt"));
  EXPECT_NE(file_text(b, "scenario.pbtxt").find("robot_file: \"robot.pbtxt\""), std::string::npos);
  EXPECT_EQ(file_text(b, "graph.pbtxt").find("robot_file"), std::string::npos);
  for (const char* f : {"graph.pbtxt", "scenario.pbtxt", "robot.pbtxt"})
    std::ofstream(dir + "/bundle/" + f) << file_text(b, f);
  const auto loaded = Graph::load(dir + "/bundle/graph.pbtxt");
  EXPECT_EQ(loaded.scenario().robot_name(), "my_delta");
  EXPECT_EQ(loaded.scenario().spec().robot_file(),
            fs::path(dir + "/bundle/robot.pbtxt").lexically_normal().string());
  EXPECT_EQ(pkm::robots::to_robot_text(loaded.scenario().robot_description()),
            pkm::robots::to_robot_text(g.scenario().robot_description()));
}

// The machine at dir/machine, with this build's programs where the bundle's units name them
// (pkmctl deploy --bin): host `host`'s bundle in dir/out installed there by its install.sh;
// the installed graph folder.
fs::path install_on_a_machine(const std::string& dir, const std::string& host,
                              const pkm::deploy::BundleOptions& o, const std::string& graph) {
  const std::string dest = dir + "/machine";
  fs::create_directories(fs::path(dest + o.bin_dir.string()).parent_path());
  if (!fs::exists(dest + o.bin_dir.string()))
    fs::create_directory_symlink(o.bin_dir, dest + o.bin_dir.string());
  const std::string out = run("DESTDIR=" + dest + " sh " + dir + "/out/" + host + "/install.sh");
  EXPECT_NE(out.find("(exit 0)"), std::string::npos) << out;
  return dest + (o.root / graph).string();
}

// Issue 32: install.sh installs everything the bundle's graph needs — one's own robot too (it
// copied graph, scenario and dds/ alone, and the installed scenario named a robot.pbtxt that was
// not there) — into the machine at $DESTDIR, whose programs it checks first.
TEST(Bundle, InstallShInstallsWhatTheGraphNeedsOnesOwnRobotToo) {
  const std::string dir = ::testing::TempDir() + "/install_sh_" + std::to_string(getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::string text = file_text_of(kData + "/three_hosts_delta.pbtxt");
  const std::string scenario_line = "scenario_file: \"small_delta.pbtxt\"";
  text.replace(text.find(scenario_line), scenario_line.size(),
               "scenario_file: \"" + kData + "/small_delta.pbtxt\"\nrobot_file: \"" + kData +
                   "/my_delta_robot.pbtxt\"");
  std::ofstream(dir + "/graph.pbtxt") << text;
  const auto g = Graph::load(dir + "/graph.pbtxt");
  pkm::deploy::BundleOptions o;
  o.bin_dir = PKM_NODE_BIN_DIR;  // one's own programs (pkmctl deploy --bin)
  pkm::deploy::write_bundles(g, dir + "/out", o);
  const std::string dest = dir + "/machine";
  EXPECT_NE(run("DESTDIR=" + dest + " sh " + dir + "/out/b/install.sh").find("is missing"),
            std::string::npos);  // the machine has no programs yet
  const fs::path installed = install_on_a_machine(dir, "b", o, g.name());
  const auto loaded = Graph::load(installed / "graph.pbtxt");
  EXPECT_EQ(loaded.scenario().robot_name(), "my_delta");
  EXPECT_TRUE(fs::exists(installed / "dds/cyclone.xml"));
  EXPECT_TRUE(
      fs::exists(dest + "/etc/systemd/system/" + pkm::deploy::target_name(g, *g.host("b"))));
}

// Issue 30: a graph whose law is one's own plugin deploys: the plugin travels in every host's
// bundle (the scenario names it bare, found beside it), install.sh installs it with the graph,
// and the installed graph loads that copy.
TEST(Bundle, APluginLawTravelsInTheBundleAndLoadsFromIt) {
  const std::string dir = ::testing::TempDir() + "/plugin_bundle_" + std::to_string(getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::string scenario = file_text_of(kData + "/small_delta.pbtxt");
  scenario = scenario.substr(0, scenario.find("controller {")) +
             "controller { label: \"test PD\" law: \"test_pd\" plugin: \"" + PKM_TEST_LAWS +
             "\" parameter { name: \"kp\" value: 400 } parameter { name: \"kd\" value: 3 } }\n";
  std::ofstream(dir + "/scenario.pbtxt") << scenario;
  std::string text = file_text_of(kData + "/three_hosts_delta.pbtxt");
  const std::string scenario_line = "scenario_file: \"small_delta.pbtxt\"";
  text.replace(text.find(scenario_line), scenario_line.size(),
               "scenario_file: \"" + dir + "/scenario.pbtxt\"");
  std::ofstream(dir + "/graph.pbtxt") << text;
  const auto g = Graph::load(dir + "/graph.pbtxt");
  pkm::deploy::BundleOptions o;
  o.bin_dir = PKM_NODE_BIN_DIR;
  pkm::deploy::write_bundles(g, dir + "/out", o);
  const std::string name = fs::path(PKM_TEST_LAWS).filename().string();
  for (const char* host : {"a", "b", "c"})  // every host loads the whole scenario
    EXPECT_EQ(file_text_of(dir + "/out/" + host + "/" + name), file_text_of(PKM_TEST_LAWS)) << host;
  EXPECT_NE(file_text_of(dir + "/out/b/scenario.pbtxt").find("plugin: \"" + name + "\""),
            std::string::npos);
  const fs::path installed = install_on_a_machine(dir, "b", o, g.name());
  const auto loaded = Graph::load(installed / "graph.pbtxt");
  EXPECT_EQ(loaded.scenario().spec().controller(0).plugin(),
            (installed / name).lexically_normal().string());
}

// Issue 32: a bundle made for the pkm-cell package installs over that version only: dpkg's record
// of the machine says which is installed.
TEST(Bundle, InstallShRefusesAMachineWithoutThePackagesVersion) {
  const std::string dir = ::testing::TempDir() + "/install_pkg_" + std::to_string(getpid());
  fs::remove_all(dir);
  const auto g = Graph::load(kData + "/three_hosts_delta.pbtxt");
  pkm::deploy::BundleOptions o;
  o.package_version = "0.1.0";
  pkm::deploy::write_bundles(g, dir + "/out", o);
  const std::string dest = dir + "/machine";
  fs::create_directories(dest + "/var/lib/dpkg");
  std::ofstream(dest + "/var/lib/dpkg/status") << "";
  const std::string install = "DESTDIR=" + dest + " sh " + dir + "/out/a/install.sh";
  std::string out = run(install);
  EXPECT_NE(out.find("this bundle needs the Debian package pkm-cell 0.1.0, which is not "
                     "installed: apt install ./pkm-cell_0.1.0_*.deb first\n\n(exit 1)"),
            std::string::npos)
      << out;
  std::ofstream(dest + "/var/lib/dpkg/status")
      << "Package: pkm-cell\nStatus: install ok installed\nArchitecture: amd64\n"
         "Version: 0.0.9\nMaintainer: m <m@example.org>\nDescription: d\n\n";
  out = run(install);
  EXPECT_NE(out.find("this bundle was made for pkm-cell 0.1.0, but pkm-cell 0.0.9 is installed"),
            std::string::npos)
      << out;
  EXPECT_FALSE(fs::exists(dest + "/etc/systemd/system"));  // nothing copied
}

// The units as written by `pkmctl deploy` pass systemd's own checker (the node executables of
// this build stand in for the installed ones).
TEST(Bundle, TheUnitsPassSystemdAnalyzeVerify) {
  if (run("command -v systemd-analyze").find("systemd-analyze") == std::string::npos)
    GTEST_FAIL() << "systemd-analyze is required (scripts/setup installs systemd)";
  const auto g = Graph::load(kData + "/three_hosts_delta.pbtxt");
  pkm::deploy::BundleOptions o;
  o.bin_dir = PKM_NODE_BIN_DIR;
  o.root = ::testing::TempDir() + "/deploy_root";
  const std::string out = ::testing::TempDir() + "/deploy_out";
  fs::remove_all(out);
  const auto dirs = pkm::deploy::write_bundles(g, out, o);
  ASSERT_EQ(dirs.size(), 3u);
  int units = 0;
  for (const auto& dir : dirs) {
    std::string files;
    for (const auto& e : fs::directory_iterator(dir / "systemd")) {
      files += " " + e.path().string();
      ++units;
    }
    const std::string out_text =
        run("SYSTEMD_LOG_LEVEL=warning systemd-analyze verify --man=no" + files);
    EXPECT_NE(out_text.find("(exit 0)"), std::string::npos) << out_text;
    // Anything systemd says about our units is a defect (its own unrelated units aside).
    for (const auto& e : fs::directory_iterator(dir / "systemd"))
      EXPECT_EQ(out_text.find(e.path().filename().string()), std::string::npos) << out_text;
    EXPECT_TRUE(fs::exists(dir / "install.sh"));
    EXPECT_TRUE(fs::exists(dir / "dds/cyclone.xml"));
  }
  EXPECT_EQ(units, 5 + 3);  // one service per node, one target per host
}

// Issue 29: on `systemctl stop` of a host's target the drive loop's units stop first (systemd
// stops in the reverse of the start order, and they start After= the host's others): the robot
// comes to rest through the supervisor while the logger still records; they get the time for it.
TEST(Bundle, TheDriveLoopsUnitsStopBeforeTheHostsOthers) {
  const std::string path =
      ::testing::TempDir() + "/one_host_" + std::to_string(getpid()) + ".pbtxt";
  std::ofstream(path) << "name: \"one\"\nscenario_file: \"" << kData
                      << "/small_delta.pbtxt\"\nmode: REALTIME\n"
                         "host { name: \"a\" address: \"10.77.0.1\" }\n"
                         "node { name: \"plant\" kind: PLANT_SERVER host: \"a\" }\n"
                         "node { name: \"supervisor\" kind: SUPERVISOR host: \"a\" }\n"
                         "node { name: \"ctrl\" kind: CONTROLLER host: \"a\" }\n"
                         "node { name: \"trajectory\" kind: TRAJECTORY host: \"a\" }\n"
                         "node { name: \"logger\" kind: LOGGER host: \"a\" }\n";
  const auto g = Graph::load(path);
  const auto a = pkm::deploy::host_bundle(g, *g.host("a"), {});
  const std::string others =
      "After=pkm-one-ctrl.service pkm-one-trajectory.service pkm-one-logger.service\n";
  for (const char* unit : {"plant", "supervisor"}) {
    const std::string text = file_text(a, std::string("systemd/pkm-one-") + unit + ".service");
    EXPECT_NE(text.find(others), std::string::npos) << text;
    EXPECT_NE(text.find("TimeoutStopSec=15\n"), std::string::npos) << text;
  }
  for (const char* unit : {"ctrl", "trajectory", "logger"}) {
    const std::string text = file_text(a, std::string("systemd/pkm-one-") + unit + ".service");
    EXPECT_EQ(text.find("After=pkm-"), std::string::npos) << text;
    EXPECT_NE(text.find("TimeoutStopSec=10\n"), std::string::npos) << text;
  }
}

// Issue 27: a graph's composed process is one unit (pkm-process --process NAME), its nodes have
// none of their own; its threads set their own priorities (the unit allows the highest).
TEST(Bundle, AComposedProcessIsOneUnit) {
  const std::string path = ::testing::TempDir() + "/composed_hosts.pbtxt";
  std::ofstream(path)
      << "scenario_file: \"" << kData << "/small_delta.pbtxt\"\nmode: REALTIME\n"
      << "host { name: \"a\" address: \"127.0.0.1\" }\n"
      << "node { kind: TRAJECTORY host: \"a\" }\n"
      << "node { kind: CONTROLLER host: \"a\" }\n"
      << "node { kind: SUPERVISOR host: \"a\" }\nnode { kind: LOGGER host: \"a\" }\n"
      << "node { kind: PLANT_SERVER host: \"a\" }\n"
      << "process { name: \"loop\" node: [\"plant_server\", \"supervisor\"] }\n";
  const auto g = Graph::load(path);
  const auto files = pkm::deploy::host_bundle(g, g.hosts()[0], {});
  std::vector<std::string> units;
  std::string loop;
  for (const auto& f : files)
    if (const std::string p = f.path.string();
        p.rfind("systemd/", 0) == 0 && p.ends_with(".service")) {
      units.push_back(p);
      if (p.find("-loop.service") != std::string::npos) loop = f.text;
    }
  EXPECT_EQ(units.size(), 4u) << "trajectory, controller, logger, and the process";
  ASSERT_FALSE(loop.empty());
  EXPECT_NE(loop.find("/pkm-process --graph "), std::string::npos) << loop;
  EXPECT_NE(loop.find(" --process loop\n"), std::string::npos) << loop;
  EXPECT_NE(loop.find("LimitRTPRIO=80"), std::string::npos) << loop;
  EXPECT_EQ(loop.find("CPUSchedulingPolicy"), std::string::npos) << loop;
  EXPECT_NE(loop.find("Restart=no"), std::string::npos) << loop;
  for (const auto& u : units) EXPECT_EQ(u.find("-plant_server.service"), std::string::npos) << u;
  EXPECT_EQ(pkm::deploy::unit_name(g, g.node("supervisor")), "pkm-" + g.name() + "-loop.service");
}

// A realtime composed process on Fast DDS would be refused by pkm-process on its host: the
// deployment refuses it here, before any bundle is written.
TEST(Bundle, ARealtimeComposedProcessOnFastDdsIsNoDeployment) {
  for (const std::string backend : {"FASTDDS", "CYCLONE"}) {
    const std::string path = ::testing::TempDir() + "/composed_" + backend + ".pbtxt";
    std::ofstream(path) << "scenario_file: \"" << kData << "/small_delta.pbtxt\"\nmode: REALTIME\n"
                        << "dds { backend: " << backend << " }\n"
                        << "host { name: \"a\" address: \"127.0.0.1\" }\n"
                        << "node { kind: TRAJECTORY host: \"a\" }\n"
                        << "node { kind: CONTROLLER host: \"a\" }\n"
                        << "node { kind: SUPERVISOR host: \"a\" }\n"
                        << "node { kind: LOGGER host: \"a\" }\n"
                        << "node { kind: PLANT_SERVER host: \"a\" }\n"
                        << "process { name: \"loop\" node: [\"plant_server\", \"supervisor\"] }\n";
    const auto g = Graph::load(path);
    const std::string out = ::testing::TempDir() + "/bundles_" + backend;
    fs::remove_all(out);
    if (backend == "CYCLONE") {
      EXPECT_EQ(pkm::deploy::write_bundles(g, out, {}).size(), 1u);
      continue;
    }
    try {
      (void)pkm::deploy::write_bundles(g, out, {});
      ADD_FAILURE() << "a realtime composed process on Fast DDS was deployed";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("process 'loop': node 'supervisor' uses Fast DDS"),
                std::string::npos)
          << e.what();
    }
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST(Bundle, AGraphWithoutHostsIsNoDeployment) {
  const auto g = Graph::load(kData + "/small_delta_cell.pbtxt");
  EXPECT_THROW((void)pkm::deploy::write_bundles(g, ::testing::TempDir() + "/none", {}),
               ConfigError);
}

// Every graph we ship loads (the loader's every check, its scenario included).
TEST(ShippedGraphs, EveryOneLoads) {
  int count = 0;
  for (const auto& e : fs::directory_iterator(PKM_GRAPH_DIR)) {
    if (e.path().extension() != ".pbtxt") continue;
    SCOPED_TRACE(e.path().string());
    EXPECT_NO_THROW((void)Graph::load(e.path()));
    ++count;
  }
  EXPECT_GE(count, 6);
  const auto failover = Graph::load(std::string(PKM_GRAPH_DIR) + "/exp6_delta_failover.pbtxt");
  ASSERT_EQ(failover.spec().supervisor().failover_size(), 1);
  EXPECT_EQ(failover.spec().supervisor().failover(0), "arise.standby");
}

TEST(MultiHostGraph, FailoverNamesStandbysOfTheGraph) {
  const std::string nodes =
      "node { kind: TRAJECTORY }\nnode { kind: CONTROLLER controller_id: \"a\" }\n"
      "node { name: \"c2\" kind: CONTROLLER controller_id: \"b\" }\n"
      "node { kind: SUPERVISOR }\nnode { kind: LOGGER }\nnode { kind: PLANT_SERVER }\n";
  expect_error(nodes + "supervisor { failover: [\"z\"] }", 8,
               "no controller node has id 'z'; expected one of: a, b");
  // The active controller may be listed: the law to fall back on once another is swapped in.
  EXPECT_EQ(error_of(nodes + "supervisor { failover: [\"a\"] }"), "(no error)");
  expect_error(nodes + "supervisor { failover: [\"b\", \"b\"] }", 8, "'b' is listed twice");
}

// Issue 14: who may write and read what, for the main job's graph. Only the plant writes the
// state, only controllers the effort, only the supervisor the command, only the operator the
// requests; every node reads requests and writes its status; the logger and the operator read
// everything; nothing else is granted.
TEST(SecurityGrants, OnlyTheLoopsOwnWriterMayWriteEachTopic) {
  const auto graph = Graph::load(std::string(PKM_GRAPH_DIR) + "/exp6_delta_failover.pbtxt");
  const auto grants = pkm::deploy::security_grants(graph);
  ASSERT_EQ(grants.size(), graph.nodes().size() + 1);
  auto has = [](const std::vector<std::string>& v, const std::string& t) {
    return std::find(v.begin(), v.end(), t) != v.end();
  };
  std::map<std::string, std::set<std::string>> writers;  // topic -> identities
  for (const auto& g : grants) {
    for (const auto& t : g.publish) writers[t].insert(g.identity);
    EXPECT_EQ(g.subject, "CN=" + graph.name() + "." + g.identity);
    if (g.identity != "operator") {
      EXPECT_TRUE(has(g.publish, "status")) << g.identity;
      EXPECT_TRUE(has(g.subscribe, "request") || has(g.subscribe, "*")) << g.identity;
    }
  }
  std::set<std::string> controllers;
  for (const auto& n : graph.nodes_of(pkm::config::CONTROLLER)) controllers.insert(n.name);
  ASSERT_EQ(controllers.size(), 2u);
  const auto one = [&](pkm::config::NodeKind kind) {
    return std::set<std::string>{graph.nodes_of(kind).front().name};
  };
  EXPECT_EQ(writers["state"], one(pkm::config::PLANT_SERVER));
  EXPECT_EQ(writers["result"], one(pkm::config::PLANT_SERVER));
  EXPECT_EQ(writers["effort"], controllers);
  EXPECT_EQ(writers["command"], one(pkm::config::SUPERVISOR));
  EXPECT_EQ(writers["active"], one(pkm::config::SUPERVISOR));
  EXPECT_EQ(writers["setpoint"], one(pkm::config::TRAJECTORY));
  EXPECT_EQ(writers["request"], std::set<std::string>{"operator"});
  // Readers: a controller reads the state but not the command; the plant the command but not
  // an effort; the operator and the logger everything.
  for (const auto& g : grants) {
    if (controllers.count(g.identity)) {
      EXPECT_TRUE(has(g.subscribe, "state"));
      EXPECT_FALSE(has(g.subscribe, "command"));
    }
    if (g.identity == graph.nodes_of(pkm::config::PLANT_SERVER).front().name) {
      EXPECT_TRUE(has(g.subscribe, "command"));
      EXPECT_FALSE(has(g.subscribe, "effort"));
    }
    if (g.identity == "operator" ||
        g.identity == graph.nodes_of(pkm::config::LOGGER).front().name) {
      EXPECT_EQ(g.subscribe, std::vector<std::string>{"*"});
    }
  }
}

// The documents say it: the governance protects every topic of the graph's domain and prefix
// (requests and replies encrypted), the permissions allow the grants on that domain within their
// validity and deny the rest.
TEST(SecurityDocuments, GovernanceAndPermissionsForTheGraphsDomainAndPrefix) {
  const auto graph = Graph::load(std::string(PKM_GRAPH_DIR) + "/exp6_delta_failover.pbtxt");
  const std::string prefix = graph.prefix(), domain = std::to_string(graph.domain());
  const std::string governance = pkm::deploy::governance_xml(graph);
  EXPECT_NE(governance.find("<id>" + domain + "</id>"), std::string::npos);
  EXPECT_NE(governance.find("<allow_unauthenticated_participants>false"), std::string::npos);
  EXPECT_NE(governance.find("<enable_join_access_control>true"), std::string::npos);
  EXPECT_NE(governance.find("<topic_expression>" + prefix + "request</topic_expression>"),
            std::string::npos);
  EXPECT_NE(governance.find("<topic_expression>" + prefix + "*</topic_expression>"),
            std::string::npos);
  EXPECT_EQ(governance.find("<enable_write_access_control>false"), std::string::npos);
  // The loop's four topics signed, their data in the clear; every other topic's data encrypted;
  // with encrypt_loop, all of it.
  auto data_protection = [&](const std::string& xml, const std::string& topic) {
    const auto at = xml.find("<topic_expression>" + prefix + topic + "</topic_expression>");
    if (at == std::string::npos) return std::string("no rule");
    const auto from = xml.find("<data_protection_kind>", at) + 22;
    return xml.substr(from, xml.find('<', from) - from);
  };
  for (const char* topic : {"state", "setpoint", "effort", "command"}) {
    EXPECT_EQ(data_protection(governance, topic), "NONE") << topic;
    EXPECT_EQ(data_protection(pkm::deploy::governance_xml(graph, true), topic), "ENCRYPT") << topic;
  }
  EXPECT_EQ(data_protection(governance, "*"), "ENCRYPT");
  EXPECT_EQ(data_protection(governance, "request"), "ENCRYPT");
  EXPECT_EQ(governance.find("<metadata_protection_kind>NONE"), std::string::npos);
  EXPECT_EQ(pkm::deploy::governance_xml(graph, true).find("<data_protection_kind>NONE"),
            std::string::npos);
  const auto grants = pkm::deploy::security_grants(graph);
  const auto& plant = *std::find_if(grants.begin(), grants.end(), [&](const auto& g) {
    return g.identity == graph.nodes_of(pkm::config::PLANT_SERVER).front().name;
  });
  const std::string p =
      pkm::deploy::permissions_xml(graph, plant, "2026-12-21T00:00:00", "2027-12-21T00:00:00");
  EXPECT_NE(p.find("<subject_name>" + plant.subject + "</subject_name>"), std::string::npos);
  EXPECT_NE(p.find("<not_before>2026-12-21T00:00:00</not_before>"), std::string::npos);
  EXPECT_NE(p.find("<not_after>2027-12-21T00:00:00</not_after>"), std::string::npos);
  EXPECT_NE(p.find("<topic>" + prefix + "state</topic>"), std::string::npos);
  EXPECT_LT(p.find("<publish>"), p.find("<topic>" + prefix + "state</topic>"));
  EXPECT_LT(p.find("<topic>" + prefix + "state</topic>"), p.find("<subscribe>"));
  EXPECT_NE(p.find("<default>DENY</default>"), std::string::npos);
  EXPECT_EQ(p.find("effort"), std::string::npos) << "the plant has nothing to do with efforts";
}

}  // namespace
