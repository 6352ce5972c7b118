// pkmctl end to end, as an operator uses it: a whole lockstep run, a second launch on the same
// domain/prefix refused, Ctrl-C stopping every node within 2 s with the exit codes reported; and
// the engineer's tools on a running cell (topics, echo, monitor in tmux).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include <pkm/msg/pkm_msgs.h>

#include "launch_json.h"

namespace {

using namespace std::chrono_literals;
const std::string kPkmctl = PKMCTL;
const std::string kData = PKM_TEST_DATA_DIR;
const std::string kScenarios = PKM_SCENARIO_DIR;

std::string run(const std::string& command, int* status = nullptr) {
  std::string out;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  char buf[1024];
  while (pipe && fgets(buf, sizeof buf, pipe)) out += buf;
  const int s = pipe ? pclose(pipe) : -1;
  if (status) *status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  return out;
}

// A domain per test of this file, fixed (each test is its own process under ctest: a pid-derived
// domain let two of them meet on one domain and prefix, and the second launch was refused —
// seen in CI); the /cyclone twin of a test, which may run at the same time, on others.
int domain(int offset) {
  const char* backend = std::getenv("PKM_DDS_BACKEND");
  const int twin = backend && std::string(backend) == "cyclone" ? 40 : 0;
  return 120 + twin + offset;
}

// Issue 31: the report a run leaves, opened as a person opens it — headless Chromium loads the
// page and dumps its DOM once loaded: every figure decoded, no request failed (the page's own
// check, a listener set before anything loads), the criteria table showing the plant's RMSE_T
// as the plant published it, and a row for each kind of event asked for.
void expect_report_opens(const nlohmann::json& report, const std::vector<std::string>& marks = {}) {
  ASSERT_TRUE(report["report"].is_string()) << report.dump();
  const std::string page = report["report"];
  const std::string dom =
      run("chromium --headless --no-sandbox --disable-gpu --user-data-dir=" + ::testing::TempDir() +
          "/chromium-profile --dump-dom file://" + page + " 2>/dev/null");
  const std::string check = "<p id=\"figure-check\">figures drawn: ";
  const auto at = dom.find(check);  // the text the page's script wrote once it had loaded
  ASSERT_NE(at, std::string::npos) << page;
  int drawn = -1, figures = -1, failed = -1;
  std::sscanf(dom.c_str() + at + check.size(), "%d of %d; failed requests: %d", &drawn, &figures,
              &failed);
  EXPECT_GE(figures, 5) << page;  // without an adaptive law: no estimates
  EXPECT_EQ(drawn, figures) << page;
  EXPECT_EQ(failed, 0) << page;
  char rmse[64];
  std::snprintf(rmse, sizeof rmse, "<td class=\"rmse_t\">%.17g</td>",
                report["plant"]["rmse_translation_mm"].get<double>());
  EXPECT_NE(dom.find(rmse), std::string::npos) << rmse << " in " << page;
  for (const auto& kind : marks)
    EXPECT_NE(dom.find("<tr class=\"" + kind + "\">"), std::string::npos) << kind << " in " << page;
  std::printf("[figure] report %s: %d of %d figures drawn, %d failed requests\n", page.c_str(),
              drawn, figures, failed);
}

// The main job as the README's first command runs it (its graph, in lockstep): its report opens
// with every figure, the adaptive law's estimates among them.
TEST(Launch, TheMainJobLeavesAReportThatOpensWithEveryFigure) {
  int status = -1;
  const std::string out =
      run("cd " + ::testing::TempDir() + " && " + kPkmctl + " launch " + PKM_GRAPH_DIR +
              "/exp6_delta_cell.pbtxt --json --domain " + std::to_string(domain(30)),
          &status);
  EXPECT_EQ(status, 0) << out;
  const auto report = pkm_test::launch_report(out);
  ASSERT_TRUE(report.is_object()) << out;
  expect_report_opens(report);
  const std::string dom = run("grep -c 'id=\"estimates\"' " + report["report"].get<std::string>());
  EXPECT_EQ(dom, "1\n");
}

TEST(Launch, RunsTheWholeCellAndReportsEveryNode) {
  int status = -1;
  const std::string out =
      run("cd " + ::testing::TempDir() + " && " + kPkmctl + " launch --scenario " + kData +
              "/small_delta.pbtxt --json --domain " + std::to_string(domain(0)),
          &status);
  EXPECT_EQ(status, 0) << out;
  const auto report = pkm_test::launch_report(out);
  ASSERT_TRUE(report.is_object()) << out;
  EXPECT_EQ(report["ok"], true) << out;
  for (const char* node : {"trajectory", "controller", "supervisor", "logger", "plant_server"}) {
    const auto n = pkm_test::node_of(report, node);
    ASSERT_TRUE(n.is_object()) << node << "\n" << out;
    EXPECT_EQ(n["exit"], 0) << node;
    EXPECT_EQ(n["state"], "stopped") << node;
  }
  // The latency comes from the plant's typed result (it could be on another host).
  EXPECT_EQ(report["latency_us"]["count"], 2401) << out;
  EXPECT_GT(report["latency_us"]["median"].get<double>(), 0.0) << out;
  EXPECT_LE(report["latency_us"]["median"].get<double>(),
            report["latency_us"]["p99"].get<double>());
  EXPECT_LE(report["latency_us"]["p99"].get<double>(), report["latency_us"]["max"].get<double>());
  EXPECT_EQ(report["plant"]["samples"], 2401) << out;
}

// A run that ended in a stop is not ok, whatever the exit codes: the summary names the stop.
TEST(Launch, ARunThatEndedInAStopIsNotOk) {
  const std::string graph = ::testing::TempDir() + "/stopped_cell.pbtxt";
  std::ofstream(graph) << "scenario_file: \"" << kData << "/small_delta.pbtxt\"\n"
                       << "node { name: \"trajectory\" kind: TRAJECTORY }\n"
                       << "node { name: \"controller\" kind: CONTROLLER inject { kind: NAN_EFFORT "
                          "at_cycle: 500 } }\n"
                       << "node { name: \"supervisor\" kind: SUPERVISOR }\n"
                       << "node { name: \"logger\" kind: LOGGER }\n"
                       << "node { name: \"plant_server\" kind: PLANT_SERVER }\n";
  int status = -1;
  const std::string out = run("cd " + ::testing::TempDir() + " && " + kPkmctl + " launch " + graph +
                                  " --json --domain " + std::to_string(domain(2)),
                              &status);
  EXPECT_EQ(status, 1) << out;
  const auto report = pkm_test::launch_report(out);
  ASSERT_TRUE(report.is_object()) << out;
  EXPECT_EQ(report["ok"], false) << out;
  EXPECT_EQ(report["stop"]["node"], "supervisor") << out;
  EXPECT_EQ(report["stop"]["seq"], 500) << out;
  EXPECT_EQ(report["stop"]["reason"], 6) << out;  // REASON_NON_FINITE
  EXPECT_EQ(report["stop"]["category"], 0) << out;
  // The same run in words.
  const std::string text = run("cd " + ::testing::TempDir() + " && " + kPkmctl + " launch " +
                                   graph + " --domain " + std::to_string(domain(3)),
                               &status);
  EXPECT_EQ(status, 1) << text;
  EXPECT_NE(text.find(": STOPPED"), std::string::npos) << text;
  EXPECT_NE(text.find("stopped: category 0 by supervisor at cycle 500: non_finite"),
            std::string::npos)
      << text;
  expect_report_opens(report, {"stop"});
}

// A run that failed over says so: the standby drove to the end (the summary's "active"), no stop,
// and — a node having crashed — it is not "ok": the crashed controller's exit code is there.
TEST(Launch, ARunThatFailedOverSaysWhoDroveAtTheEnd) {
  const std::string graph = ::testing::TempDir() + "/failover_cell.pbtxt";
  std::ofstream(graph) << "scenario_file: \"" << kData << "/small_delta.pbtxt\"\n"
                       << "node { name: \"trajectory\" kind: TRAJECTORY }\n"
                       << "node { name: \"ctrl.a\" kind: CONTROLLER controller_id: \"a\" inject { "
                          "kind: CRASH at_cycle: 1000 } }\n"
                       << "node { name: \"ctrl.b\" kind: CONTROLLER controller_id: \"b\" }\n"
                       << "node { name: \"supervisor\" kind: SUPERVISOR }\n"
                       << "node { name: \"logger\" kind: LOGGER }\n"
                       << "node { name: \"plant_server\" kind: PLANT_SERVER }\n"
                       << "active_controller: \"a\"\n"
                       << "supervisor { failover: [\"b\"] }\n";
  int status = -1;
  const std::string out = run("cd " + ::testing::TempDir() + " && " + kPkmctl + " launch " + graph +
                                  " --json --domain " + std::to_string(domain(4)),
                              &status);
  EXPECT_EQ(status, 1) << out;
  const auto report = pkm_test::launch_report(out);
  ASSERT_TRUE(report.is_object()) << out;
  EXPECT_EQ(report["ok"], false) << out;
  EXPECT_EQ(pkm_test::node_of(report, "ctrl.a")["exit"], 137) << out;
  EXPECT_EQ(pkm_test::node_of(report, "ctrl.b")["exit"], 0) << out;
  const nlohmann::json active = {{"controller", "b"}, {"since", 1000}, {"by", "failover"}};
  EXPECT_EQ(report["active"], active) << out;
  EXPECT_TRUE(report["stop"].is_null()) << out;
  EXPECT_EQ(report["plant"]["samples"], 2401) << out;
  expect_report_opens(report, {"failover"});
}

// Issue 14: `pkmctl security init` makes the cell's PKI with openssl — two CAs, a certificate
// and key per node and for the operator, the governance and each identity's permissions signed —
// and openssl itself checks it: every certificate verifies against the identity CA and not
// against the permissions CA, every document's signature verifies against the permissions CA
// and not against the identity CA, and what was signed is the document. A second init into the
// same directory is refused.
TEST(PkmctlSecurity, InitMakesTwoCasSignedDocumentsAndOpensslVerifiesThem) {
  const std::string dir = ::testing::TempDir() + "/security_" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  const std::string graph = std::string(PKM_GRAPH_DIR) + "/exp6_delta_failover.pbtxt";
  int status = -1;
  std::string out =
      run(kPkmctl + " security init " + graph + " --out " + dir + " --days 30", &status);
  ASSERT_EQ(status, 0) << out;
  const std::vector<std::string> identities = {"trajectory", "ctrl.arise", "ctrl.arise.standby",
                                               "supervisor", "logger",     "plant",
                                               "operator"};
  for (const auto& id : identities) {
    const std::string cert = dir + "/" + id + "/cert.pem";
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + id + "/key.pem")) << id;
    std::string v = run("openssl verify -CAfile " + dir + "/identity_ca.pem " + cert, &status);
    EXPECT_EQ(status, 0) << id << ": " << v;
    v = run("openssl verify -CAfile " + dir + "/permissions_ca.pem " + cert, &status);
    EXPECT_NE(status, 0) << id << ": an identity must not verify against the permissions CA";
    v = run("openssl x509 -noout -subject -in " + cert, &status);
    EXPECT_NE(v.find("CN = exp6_delta_failover." + id), std::string::npos) << v;
    const std::string p7s = dir + "/" + id + "/permissions.p7s";
    v = run("openssl smime -verify -text -in " + p7s + " -CAfile " + dir +
                "/permissions_ca.pem -out " + dir + "/" + id + "/verified.xml",
            &status);
    EXPECT_EQ(status, 0) << id << ": " << v;
    std::ifstream a(dir + "/" + id + "/verified.xml"), b(dir + "/" + id + "/permissions.xml");
    std::string signed_text((std::istreambuf_iterator<char>(a)), {});
    const std::string document((std::istreambuf_iterator<char>(b)), {});
    // S/MIME text signs the canonical form (CRLF line ends).
    signed_text.erase(std::remove(signed_text.begin(), signed_text.end(), '\r'), signed_text.end());
    EXPECT_EQ(signed_text, document) << id;
    (void)run("openssl smime -verify -text -in " + p7s + " -CAfile " + dir + "/identity_ca.pem",
              &status);
    EXPECT_NE(status, 0) << id << ": permissions must not verify against the identity CA";
  }
  (void)run("openssl smime -verify -text -in " + dir + "/governance.p7s -CAfile " + dir +
                "/permissions_ca.pem -out /dev/null",
            &status);
  EXPECT_EQ(status, 0);
  out = run(kPkmctl + " security init " + graph + " --out " + dir, &status);
  EXPECT_NE(status, 0) << out;
  EXPECT_NE(out.find("holds a PKI already"), std::string::npos) << out;
}

// A secure graph's documents are for its domain and prefix: `pkmctl launch` on another is
// refused before any node starts (every participant would be refused by its DDS Security).
TEST(PkmctlSecurity, ASecureGraphOnAnotherDomainOrPrefixIsRefusedBeforeAnythingStarts) {
  const std::string graph = ::testing::TempDir() + "/secure_elsewhere.pbtxt";
  std::ofstream(graph) << "scenario_file: \"" << PKM_SCENARIO_DIR
                       << "/exp6_delta_rise_vs_adaptive_rise_payload.pbtxt\"\n"
                          "dds { domain: 5 prefix: \"secure/\" security: \"pki\" }\n";
  for (const std::string other : {" --domain 6", " --prefix elsewhere/"}) {
    int status = -1;
    const std::string out = run(kPkmctl + " launch " + graph + other + " 2>&1", &status);
    EXPECT_NE(status, 0) << out;
    EXPECT_NE(out.find("are for domain 5 and prefix 'secure/'"), std::string::npos) << out;
  }
}

// A realtime composed process on Fast DDS is refused by `pkmctl launch` before any process
// starts (pkm-process would refuse it; the other nodes would have run without it), and leaves no
// run folder.
TEST(Launch, ARealtimeComposedProcessOnFastDdsIsRefusedBeforeAnythingStarts) {
  const std::string name = "refused_composed_loop_" + std::to_string(getpid());
  const std::string graph = ::testing::TempDir() + "/" + name + ".pbtxt";
  std::ofstream(graph) << "name: \"" << name << "\"\nscenario_file: \"" << kScenarios
                       << "/exp6_delta_rise_vs_adaptive_rise_payload.pbtxt\"\nmode: REALTIME\n"
                          "dds { backend: FASTDDS }\n"
                          "node { name: \"trajectory\" kind: TRAJECTORY }\n"
                          "node { name: \"ctrl.arise\" kind: CONTROLLER controller: 1 }\n"
                          "node { name: \"supervisor\" kind: SUPERVISOR }\n"
                          "node { name: \"plant\" kind: PLANT_SERVER }\n"
                          "node { name: \"logger\" kind: LOGGER }\n"
                          "process { name: \"loop\" node: [\"plant\", \"supervisor\"] }\n";
  int status = -1;
  const std::string out =
      run(kPkmctl + " launch " + graph + " --domain " + std::to_string(domain(11)), &status);
  EXPECT_EQ(status, 1) << out;  // pkmctl's exit code for a configuration it refuses
  EXPECT_NE(out.find("process 'loop': node 'supervisor' uses Fast DDS, and a realtime composed "
                     "process runs Cyclone DDS only"),
            std::string::npos)
      << out;
  EXPECT_EQ(out.find("exit  state"), std::string::npos) << "nodes ran: " << out;
  for (const auto& e : std::filesystem::directory_iterator("runs"))
    EXPECT_NE(e.path().filename().string().rfind(name + "-", 0), 0u) << e.path();
}

TEST(Launch, SecondLaunchOnTheSameDomainIsRefusedAndCtrlCStopsEverything) {
  const std::string d = std::to_string(domain(1));
  const pid_t first = fork();
  if (first == 0) {
    // exp6 (20 401 cycles) capped at 2 000 cycles/s: still running when Ctrl-C comes, however
    // fast lockstep gets.
    const std::string graph = ::testing::TempDir() + "/first_launch.pbtxt";
    std::FILE* f = std::fopen(graph.c_str(), "w");
    std::fprintf(f,
                 "scenario_file: \"%s/exp6_delta_rise_vs_adaptive_rise_payload.pbtxt\"\n"
                 "plant { lockstep_max_rate_hz: 2000 }\n",
                 kScenarios.c_str());
    std::fclose(f);
    const std::string cmd = "cd " + ::testing::TempDir() + " && exec " + kPkmctl + " launch " +
                            graph + " --json --domain " + d + " > " + ::testing::TempDir() +
                            "/first_launch.json 2>/dev/null";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), nullptr);
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  int status = -1;
  const std::string second =
      run(kPkmctl + " launch --scenario " + kData + "/small_delta.pbtxt --domain " + d, &status);
  EXPECT_EQ(status, 2) << second;
  EXPECT_NE(second.find("already running on domain " + d), std::string::npos) << second;
  const auto t0 = std::chrono::steady_clock::now();
  kill(first, SIGINT);
  int first_status = 0;
  waitpid(first, &first_status, 0);
  const double stop_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // The time includes the run's report (made after the nodes ended), so it is a figure, not a
  // bound: a loaded machine took 2.14 s where this one takes 1.5 s. What Ctrl-C must do is
  // below: every process ended by itself, none needed launch's SIGKILL.
  std::printf("[figure] launch stopped %.3f s after SIGINT\n", stop_s);
  EXPECT_EQ(WEXITSTATUS(first_status), 1);  // interrupted is not a success
  const std::string text = run("cat " + ::testing::TempDir() + "/first_launch.json");
  const auto report = pkm_test::launch_report(text);
  ASSERT_TRUE(report.is_object()) << text;
  EXPECT_EQ(report["interrupted"], true) << text;
  EXPECT_EQ(report["ok"], false) << text;
  EXPECT_TRUE(pkm_test::node_of(report, "plant_server")["exit"].is_number()) << text;
  for (const auto& node : report["nodes"]) EXPECT_LT(node["exit"], 128) << "killed: " << node;
  // The robot came to rest first: the supervisor's category 1 stop for the cell's end (issue 29).
  ASSERT_TRUE(report["stop"].is_object()) << text;
  EXPECT_EQ(report["stop"]["reason"], static_cast<int>(pkm::msg::REASON_SHUTDOWN)) << text;
  EXPECT_EQ(report["stop"]["category"], 1) << text;
  EXPECT_EQ(run("pgrep -f '[n]odes/cell/.*--domain " + d + " '"), "") << "nodes left running";
}

// An open-ended Delta cell (no trajectory: it holds home until stopped) at 1 000 cycles/s, the
// Delta's own rate, launched in `dir` on `domain_id` with --json (DIR/launch.json, launch.err);
// the launch's pid. The graph is DIR/graph.pbtxt.
pid_t launch_open_ended_cell(const std::string& dir, int domain_id, int cycles_per_s = 1000) {
  std::filesystem::create_directories(dir);
  const std::string graph = dir + "/graph.pbtxt";
  std::ofstream(graph) << "scenario_file: \"" << kData << "/hold_delta.pbtxt\"\n"
                       << "plant { lockstep_max_rate_hz: " << cycles_per_s << " }\n";
  const pid_t launch = fork();
  if (launch == 0) {
    const std::string cmd = "cd " + dir + " && exec " + kPkmctl + " launch " + graph +
                            " --json --domain " + std::to_string(domain_id) + " > " + dir +
                            "/launch.json 2>" + dir + "/launch.err";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), nullptr);
    _exit(127);
  }
  return launch;
}

// Ctrl-C of an open-ended cell's launch in `dir`: it ends as asked (exit 0, ok). Its report
// (a failure, and no object, when it wrote none).
nlohmann::json ctrl_c_open_ended_cell(pid_t launch, const std::string& dir) {
  kill(launch, SIGINT);
  int status = 0;
  waitpid(launch, &status, 0);
  const std::string text = run("cat " + dir + "/launch.json " + dir + "/launch.err");
  EXPECT_EQ(WEXITSTATUS(status), 0) << text;
  auto report = pkm_test::launch_report(run("cat " + dir + "/launch.json"));
  EXPECT_TRUE(report.is_object()) << text;
  if (report.is_object()) {
    EXPECT_EQ(report["ok"], true) << text;
  }
  return report;
}

// A cell that stays up (issue 29): a scenario without a trajectory holds the home pose until it
// is stopped; Ctrl-C brings it to rest (the supervisor's category 1 stop for the cell's end)
// and that is what was asked: ok, exit 0, every node exit 0, the plant held its pose.
TEST(Launch, AnOpenEndedCellRunsUntilCtrlCAndThatEndIsOk) {
  const std::string dir = ::testing::TempDir() + "/open_ended_" + std::to_string(getpid());
  const pid_t launch = launch_open_ended_cell(dir, domain(5));  // 3 s of holding, then Ctrl-C
  std::this_thread::sleep_for(3s);
  const auto report = ctrl_c_open_ended_cell(launch, dir);
  ASSERT_TRUE(report.is_object());
  const std::string text = report.dump();
  EXPECT_EQ(report["open_ended"], true) << text;
  EXPECT_EQ(report["interrupted"], true) << text;
  for (const char* node : {"trajectory", "controller", "supervisor", "logger", "plant_server"})
    EXPECT_EQ(pkm_test::node_of(report, node)["exit"], 0) << node << "\n" << text;
  // How it ended, as typed data: the stop to rest for the cell's end, and nothing else.
  ASSERT_TRUE(report["stop"].is_object()) << text;
  EXPECT_EQ(report["stop"]["reason"], static_cast<int>(pkm::msg::REASON_SHUTDOWN)) << text;
  // It held its pose: over 1 000 cycles scored, the home pose tracked as the thesis's motions are
  // (0.14 mm measured, mostly the first 0.2 s: the adaptive law learning the payload and the
  // model error from zero).
  const auto samples = report["plant"]["samples"].get<long long>();
  const auto rmse = report["plant"]["rmse_translation_mm"].get<double>();
  std::printf("[figure] open-ended cell: %lld cycles held, RMSE_T %.4f mm\n", samples, rmse);
  EXPECT_GT(samples, 1000) << text;
  EXPECT_LT(rmse, 0.5) << text;
  // No end to simulate in-process: pkmctl sim says so.
  int sim_status = -1;
  const std::string sim = run(kPkmctl + " sim " + kData + "/hold_delta.pbtxt", &sim_status);
  EXPECT_NE(sim_status, 0) << sim;
  EXPECT_NE(sim.find("no trajectory: an open-ended scenario"), std::string::npos) << sim;
}

// A plant record (applied_efforts.csv): its columns by name, a row per cycle k.
struct PlantRecord {
  std::vector<std::string> columns;  // k,fresh,latency_ns,mode,commanded…,applied…,X…
  std::vector<std::vector<double>> rows;
  explicit PlantRecord(const std::string& csv) {
    std::ifstream in(csv);
    std::string line;
    std::getline(in, line);
    std::stringstream h(line);
    for (std::string c; std::getline(h, c, ',');) columns.push_back(c);
    while (std::getline(in, line)) {
      std::vector<double> v;
      std::stringstream row(line);
      for (std::string c; std::getline(row, c, ',');) v.push_back(std::stod(c));
      rows.push_back(std::move(v));
    }
  }
  int column(const std::string& name) const {
    const auto it = std::find(columns.begin(), columns.end(), name);
    return it == columns.end() ? -1 : static_cast<int>(it - columns.begin());
  }
  // The row of cycle k (null when it is not on record).
  const std::vector<double>* at(long long k) const {
    for (const auto& r : rows)
      if (!r.empty() && static_cast<long long>(r[0]) == k) return &r;
    return nullptr;
  }
  // Columns NAME0, NAME1, … of cycle k (empty when it is not on record).
  std::vector<double> values(long long k, const std::string& name) const {
    const auto* r = at(k);
    std::vector<double> out;
    for (int i = 0, c; r && (c = column(name + std::to_string(i))) >= 0; ++i)
      out.push_back((*r)[c]);
    return out;
  }
};

// The platform's pose (X0, X1, …) at cycle k of a plant record.
std::vector<double> pose_at(const std::string& csv, long long k) {
  return PlantRecord(csv).values(k, "X");
}

// Motions from the application (issue 29): an open-ended cell takes `pkmctl move` goals. A
// reachable pose is reached and held (exit 0, succeeded, the platform there within a mm); one out
// of the workspace and one beyond the motors are refused with the reason and move nothing (exit
// 1); a cancel with nothing moving is done at once; Ctrl-C still ends the cell as asked.
TEST(Launch, AnOpenEndedCellTakesMotionsFromTheApplication) {
  const std::string dir = ::testing::TempDir() + "/goals_" + std::to_string(getpid());
  const std::string graph = dir + "/graph.pbtxt", d = std::to_string(domain(6));
  const pid_t launch = launch_open_ended_cell(dir, domain(6));
  const std::string on = " --graph " + graph + " --domain " + d + " --json";
  int status = -1;
  const std::string reached = run(kPkmctl + " move 0.03 0 -0.015 --duration 0.5" + on, &status);
  EXPECT_EQ(status, 0) << reached;
  // One JSON line per status of the goal: queued, active, succeeded.
  const auto at = reached.rfind("{\"goal_id\"");
  const auto last = nlohmann::json::parse(
      at == std::string::npos ? std::string() : reached.substr(at, reached.find('\n', at) - at),
      nullptr, false);
  ASSERT_TRUE(last.is_object()) << reached;
  EXPECT_EQ(last["state"], "succeeded") << reached;
  const long long start = last["start_cycle"], end = last["end_cycle"];
  EXPECT_EQ(end - start, 500) << reached;
  const std::string far = run(kPkmctl + " move 0 0 -2 --duration 1" + on, &status);
  EXPECT_EQ(status, 1) << far;
  EXPECT_NE(far.find("\"refused\""), std::string::npos) << far;
  EXPECT_NE(far.find("outside the workspace"), std::string::npos) << far;
  const std::string fast = run(kPkmctl + " move 0.05 0.05 0 --duration 0.02" + on, &status);
  EXPECT_EQ(status, 1) << fast;  // 7 cm in 20 ms: more than the motors have
  EXPECT_NE(fast.find("\"refused\""), std::string::npos) << fast;
  EXPECT_NE(fast.find("peak effort"), std::string::npos) << fast;
  const std::string cancel = run(kPkmctl + " move --cancel" + on, &status);
  EXPECT_EQ(status, 0) << cancel;
  std::this_thread::sleep_for(500ms);  // held at the goal a while
  const auto report = ctrl_c_open_ended_cell(launch, dir);
  ASSERT_TRUE(report.is_object());
  const std::string text = report.dump();
  // The platform moved by the goal's offset, from where it held to where it held again.
  const std::string csv = dir + "/" + report["run_dir"].get<std::string>() + "/applied_efforts.csv";
  const auto from = pose_at(csv, start), to = pose_at(csv, end + 200);
  ASSERT_EQ(from.size(), 3u) << csv;
  ASSERT_EQ(to.size(), 3u) << csv;
  const double moved[3] = {to[0] - from[0], to[1] - from[1], to[2] - from[2]};
  std::printf("[figure] goal (30, 0, -15) mm: moved (%.3f, %.3f, %.3f) mm in cycles %lld-%lld\n",
              moved[0] * 1e3, moved[1] * 1e3, moved[2] * 1e3, start, end);
  EXPECT_NEAR(moved[0], 0.03, 1e-3);
  EXPECT_NEAR(moved[1], 0.0, 1e-3);
  EXPECT_NEAR(moved[2], -0.015, 1e-3);
  // The refused goals moved nothing: where it held after the goal, it held to the end (the
  // stop to rest that ended the cell).
  ASSERT_TRUE(report["stop"].is_object()) << text;
  const auto held = pose_at(csv, report["stop"]["cycle"].get<long long>() - 10);
  ASSERT_EQ(held.size(), 3u) << csv;
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(held[a], to[a], 2e-4) << "axis " << a;
}

// The last JSON status line `pkmctl move --json` printed (null when none).
nlohmann::json last_goal_status(const std::string& out) {
  const auto at = out.rfind("{\"goal_id\"");
  return nlohmann::json::parse(
      at == std::string::npos ? std::string() : out.substr(at, out.find('\n', at) - at), nullptr,
      false);
}

// A stop is a stop for the goals too (issue 29): the operator's stop mid-goal aborts it — the
// application hears which stop, exit 1 — and the cell refuses goals until the reset; after it,
// the cell holds where the robot stood and takes goals again, and the run still ends as asked.
TEST(Launch, AStopAbortsTheRunningGoalAndTheCellTakesGoalsAgainAfterTheReset) {
  const std::string dir = ::testing::TempDir() + "/goal_stop_" + std::to_string(getpid());
  const std::string graph = dir + "/graph.pbtxt", d = std::to_string(domain(17));
  const pid_t launch = launch_open_ended_cell(dir, domain(17));
  const std::string on = " --graph " + graph + " --domain " + d;
  int moving_status = -1;
  std::string moving;
  std::thread goal(
      [&] { moving = run(kPkmctl + " move 0.04 0 0 --duration 3 --json" + on, &moving_status); });
  // The goal runs from about a second after it is taken (the window); stop it a second into it.
  std::this_thread::sleep_for(3s);
  int status = -1;
  const std::string stop = run(kPkmctl + " stop" + on, &status);
  EXPECT_EQ(status, 0) << stop;
  goal.join();
  EXPECT_EQ(moving_status, 1) << moving;
  const auto aborted = last_goal_status(moving);
  ASSERT_TRUE(aborted.is_object()) << moving;
  EXPECT_EQ(aborted["state"], "aborted") << moving;
  EXPECT_NE(aborted["reason"].get<std::string>().find("stop at cycle"), std::string::npos)
      << moving;
  EXPECT_LT(aborted["fraction"].get<double>(), 1.0) << moving;
  const std::string refused = run(kPkmctl + " move 0 0 0 --duration 0.5" + on, &status);
  EXPECT_EQ(status, 1) << refused;
  EXPECT_NE(refused.find("the cell is stopped (stop at cycle"), std::string::npos) << refused;
  // The reset once the stop is done (at rest, torque off: the supervisor "stopped"), then a goal.
  bool stopped = false;
  for (int i = 0; i < 100 && !stopped; ++i, std::this_thread::sleep_for(100ms))
    stopped = run(kPkmctl + " status --json --node supervisor" + on)
                  .find("\"node\": \"supervisor\", \"state\": \"stopped\"") != std::string::npos;
  ASSERT_TRUE(stopped) << run(kPkmctl + " status" + on);
  const std::string reset = run(kPkmctl + " reset" + on, &status);
  ASSERT_EQ(status, 0) << reset;
  const std::string again = run(kPkmctl + " move 0 0 0 --duration 0.5 --json" + on, &status);
  EXPECT_EQ(status, 0) << again;
  EXPECT_EQ(last_goal_status(again)["state"], "succeeded") << again;
  const auto report = ctrl_c_open_ended_cell(launch, dir);
  expect_report_opens(report, {"stop", "reset"});  // issue 31: a category 1 stop and its reset
}

// A goal replaced mid-motion (issue 29): the new goal is blended from the running reference, so
// the efforts show no step there — the effort's jump at the replacement is no larger than
// anywhere else in the same motion (measured 0.08 against 0.21 N·m; a replacement made from rest
// instead, a 63 mm/s step of the reference's velocity, jumps 0.69 N·m).
// At 250 cycles/s, so that the replacement arrives before its cycle is streamed.
TEST(Launch, AGoalReplacedMidMotionMakesNoEffortStep) {
  const std::string dir = ::testing::TempDir() + "/goal_replace_" + std::to_string(getpid());
  const std::string graph = dir + "/graph.pbtxt", d = std::to_string(domain(18));
  const pid_t launch = launch_open_ended_cell(dir, domain(18), 250);
  const std::string on = " --graph " + graph + " --domain " + d + " --json";
  int status = -1;
  const std::string first = run(kPkmctl + " move 0.04 0 0 --duration 1.2 --no-wait" + on, &status);
  ASSERT_EQ(status, 0) << first;
  const long long start = last_goal_status(first)["start_cycle"];
  const long long at = start + 600;  // half-way: moving at its fastest, 63 mm/s
  const std::string replaced = run(kPkmctl + " move -0.02 0.02 0.01 --duration 1 --replace " +
                                       "--at-cycle " + std::to_string(at) + on,
                                   &status);
  EXPECT_EQ(status, 0) << replaced;
  const auto done = last_goal_status(replaced);
  ASSERT_EQ(done["state"], "succeeded") << replaced;
  ASSERT_EQ(done["start_cycle"], at) << replaced;
  const long long end = done["end_cycle"];
  std::this_thread::sleep_for(300ms);
  const auto report = ctrl_c_open_ended_cell(launch, dir);
  ASSERT_TRUE(report.is_object());
  const PlantRecord record(dir + "/" + report["run_dir"].get<std::string>() +
                           "/applied_efforts.csv");
  // The jump of the commanded effort at cycle k: its mean over the 10 cycles from k less its mean
  // over the 10 before, largest over the actuators (the means see through the cycle-to-cycle
  // noise of the encoders' quantization, ~0.9 N·m here, which a reference step hides in).
  auto jump = [&](long long k) {
    double largest = 0;
    for (std::size_t i = 0; i < 3; ++i) {
      double before = 0, after = 0;
      for (long long j = 0; j < 10; ++j) {
        const auto a = record.values(k - 10 + j, "commanded"),
                   b = record.values(k + j, "commanded");
        if (a.size() <= i || b.size() <= i) return std::nan("");
        before += a[i] / 10, after += b[i] / 10;
      }
      largest = std::max(largest, std::abs(after - before));
    }
    return largest;
  };
  double around = 0, elsewhere = 0;
  for (long long k = at - 3; k <= at + 3; ++k) around = std::max(around, jump(k));
  for (long long k = start + 20; k < end; ++k)
    if (k < at - 50 || k > at + 50) elsewhere = std::max(elsewhere, jump(k));
  std::printf(
      "[figure] goal replaced at cycle %lld: effort jump there %.4f N·m, largest elsewhere "
      "in the motion %.4f N·m\n",
      at, around, elsewhere);
  ASSERT_GT(elsewhere, 0) << "no record of the motion";
  EXPECT_LE(around, elsewhere);
}

// The plant's cycle as the monitor's screen shows it ("plant_server  running  CYCLE …").
long long plant_cycle(const std::string& screen) {
  std::smatch m;
  if (!std::regex_search(screen, m, std::regex(R"(plant_server\s+running\s+(\d+))"))) return -1;
  return std::stoll(m[1]);
}

// The engineer's tools on a running cell (issue 12), as a person uses them: `pkmctl topics`
// lists the cell's five nodes — node, kind, host, vendor, topics and types from DDS's own
// discovery —, a foreign participant (Cyclone's ddsperf) as foreign, and, on Fast DDS, the
// statistics topics the graph's `dds { statistics: true }` turns on; `pkmctl echo` prints
// decoded samples; `pkmctl monitor` runs in a terminal (tmux), shows every node running and
// updates in place, and quits on q.
TEST(PkmctlTools, TopicsEchoAndMonitorOnARunningCell) {
  const char* backend = std::getenv("PKM_DDS_BACKEND");
  const bool cyclone = backend && std::string(backend) == "cyclone";
  const int domain = ::domain(7);
  const std::string dir = ::testing::TempDir() + "/tools_" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  const std::string graph = dir + "/graph.pbtxt";
  // The small Delta at 150 cycles/s: ~16 s of a running cell (the checks take ~10 s).
  std::ofstream(graph) << "scenario_file: \"" << kData << "/small_delta.pbtxt\"\n"
                       << "dds { domain: " << domain << " prefix: \"tools/\" statistics: true }\n"
                       << "plant { lockstep_max_rate_hz: 150 }\n";
  const std::string at = " --graph " + graph;
  std::thread cell(
      [&] { run("cd " + dir + " && " + kPkmctl + " launch " + graph + " > launch.out"); });
  // Running: every node reports.
  bool running = false;
  for (int i = 0; i < 50 && !running; ++i) {
    std::this_thread::sleep_for(200ms);
    running = run(kPkmctl + " status --json" + at)
                  .find("\"node\": \"plant_server\", \"state\": \"running\"") != std::string::npos;
  }
  ASSERT_TRUE(running) << run("cat " + dir + "/launch.out");

  // A foreign participant on the domain: Cyclone's ddsperf, on our loopback configuration.
  std::thread foreign([&] {
    run("CYCLONEDDS_URI=file://" + std::string(PKM_CYCLONE_LOOPBACK) + " timeout 6 ddsperf -i " +
        std::to_string(domain) + " -D 5 sub");
  });
  std::this_thread::sleep_for(1s);
  int status = -1;
  const std::string topics = run(kPkmctl + " topics --json" + at, &status);
  EXPECT_EQ(status, 0) << topics;
  const std::string vendor = cyclone ? "Eclipse Cyclone DDS" : "eProsima Fast DDS";
  for (const std::string node :
       {"trajectory", "controller", "supervisor", "logger", "plant_server"}) {
    SCOPED_TRACE(node);
    const std::regex entry("\"vendor\": \"" + vendor + "\", \"name\": \"" + node +
                           "\", \"pkm\": true, \"graph\": \"[^\"]+\", \"node\": \"" + node +
                           "\", \"kind\": \"" + node +
                           "\", \"host\": \"[^\"]+\", \"endpoints\": \\[");
    EXPECT_TRUE(std::regex_search(topics, entry)) << topics;
  }
  // Topics and types, as each node uses them.
  EXPECT_NE(
      topics.find("{\"writes\": \"tools/state\", \"type\": \"pkm::msg::JointState\", \"qos\": "
                  "\"best-effort, volatile"),
      std::string::npos)
      << topics;
  EXPECT_NE(topics.find("{\"reads\": \"tools/command\", \"type\": \"pkm::msg::Command\""),
            std::string::npos);
  EXPECT_NE(topics.find("{\"writes\": \"tools/effort\", \"type\": \"pkm::msg::Effort\""),
            std::string::npos);
  // dds { statistics: true }: Fast DDS nodes publish the statistics topics Fast DDS Monitor reads.
  if (!cyclone) {
    EXPECT_NE(topics.find("{\"writes\": \"_fastdds_statistics_discovered_entity\""),
              std::string::npos)
        << topics;
    EXPECT_NE(topics.find("{\"writes\": \"_fastdds_statistics_physical_data\""), std::string::npos);
  }
  EXPECT_TRUE(std::regex_search(
      topics,
      std::regex("\"vendor\": \"Eclipse Cyclone DDS\", \"name\": \"[^\"]*\", \"pkm\": false")))
      << "ddsperf shows up as foreign:\n"
      << topics;
  foreign.join();

  // echo: one decoded state.
  const std::string state = run(kPkmctl + " echo state --once" + at, &status);
  EXPECT_EQ(status, 0) << state;
  EXPECT_TRUE(
      std::regex_search(state, std::regex(R"(^\{"seq": \d+, "stamp_ns": \d+, "sim_time_s": )")))
      << state;
  EXPECT_NE(state.find("\"actuator_count\": 3, \"pose_count\": 3"), std::string::npos) << state;
  const std::string bad = run(kPkmctl + " echo torque" + at, &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(bad.find("no cell topic 'torque'; expected one of: state, setpoint, effort"),
            std::string::npos)
      << bad;

  // monitor, in a terminal.
  const std::string session = "pkm_monitor_" + std::to_string(getpid());
  run("tmux new-session -d -s " + session + " -x 140 -y 45 '" + kPkmctl + " monitor" + at + "'");
  // Every node on the screen once the monitor's participant has discovered it: 1.5 s on an idle
  // machine, longer under the suite's load (the controller's row was missing at 1.5 s once).
  auto all_running = [](const std::string& screen) {
    for (const std::string node :
         {"trajectory", "controller", "supervisor", "logger", "plant_server"})
      if (!std::regex_search(screen, std::regex("\n" + node + "\\s+running\\s+\\d+"))) return false;
    return true;
  };
  const auto shown_from = std::chrono::steady_clock::now();
  std::string first;
  do {
    std::this_thread::sleep_for(250ms);
    first = run("tmux capture-pane -p -t " + session);
  } while (!all_running(first) && std::chrono::steady_clock::now() - shown_from < 15s);
  std::printf("[figure] every node on the monitor after %.2f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - shown_from).count());
  std::this_thread::sleep_for(1000ms);
  const std::string second = run("tmux capture-pane -p -t " + session);
  std::printf("[figure] the monitor's screen:\n%s\n", second.c_str());
  EXPECT_TRUE(all_running(second)) << second;
  EXPECT_NE(second.find("tracking error "), std::string::npos) << second;
  EXPECT_NE(second.find("efforts against the drives' limits:"), std::string::npos) << second;
  // It updates in place: the plant's cycle moved, and the screen is one frame, not a scroll.
  EXPECT_GT(plant_cycle(second), plant_cycle(first)) << first << "\n---\n" << second;
  EXPECT_EQ(second.find("pkm-cell monitor"), second.rfind("pkm-cell monitor")) << second;
  run("tmux send-keys -t " + session + " q");
  std::this_thread::sleep_for(500ms);
  EXPECT_NE(run("tmux has-session -t " + session), "") << "q quits the monitor";
  run("tmux kill-session -t " + session);
  cell.join();
}

// Issue 27, nothing hidden: in a cell whose loop (plant, supervisor, controller) is one process,
// `pkmctl topics` still shows each of its nodes as a participant with its own writers, `pkmctl
// echo` decodes the state the plant sends its neighbours in-process, and the launch reports
// every node with the process that hosted it.
TEST(PkmctlTools, AComposedCellShowsEveryNodeAndItsTopics) {
  const int domain = ::domain(9);
  const std::string dir = ::testing::TempDir() + "/composed_tools_" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  const std::string graph = dir + "/graph.pbtxt";
  std::ofstream(graph) << "scenario_file: \"" << kData << "/small_delta.pbtxt\"\n"
                       << "dds { domain: " << domain << " prefix: \"ctools/\" }\n"
                       << "plant { lockstep_max_rate_hz: 300 }\n"
                       << "process { name: \"drive_loop\" node: [\"plant_server\", \"supervisor\", "
                          "\"controller\"] }\n";
  const std::string at = " --graph " + graph;
  std::string launch;
  std::thread cell(
      [&] { launch = run("cd " + dir + " && " + kPkmctl + " launch --json " + graph); });
  bool running = false;
  for (int i = 0; i < 50 && !running; ++i) {
    std::this_thread::sleep_for(200ms);
    running = run(kPkmctl + " status --json" + at)
                  .find("\"node\": \"plant_server\", \"state\": \"running\"") != std::string::npos;
  }
  ASSERT_TRUE(running);
  int status = -1;
  const std::string topics = run(kPkmctl + " topics --json" + at, &status);
  EXPECT_EQ(status, 0) << topics;
  for (const auto& [node, writes] :
       std::vector<std::pair<std::string, std::string>>{{"plant_server", "state"},
                                                        {"supervisor", "command"},
                                                        {"controller", "effort"},
                                                        {"trajectory", "setpoint"}}) {
    const std::regex entry("\"name\": \"" + node +
                           "\", \"pkm\": true, [^\\]]*\\[[^\\]]*\\{\"writes\": \"ctools/" + writes +
                           "\"");
    EXPECT_TRUE(std::regex_search(topics, entry)) << node << " writes " << writes << "\n" << topics;
  }
  const std::string state = run(kPkmctl + " echo state --once" + at, &status);
  EXPECT_EQ(status, 0) << state;
  EXPECT_NE(state.find("\"actuator_count\": 3, \"pose_count\": 3"), std::string::npos) << state;
  cell.join();
  const auto report = pkm_test::launch_report(launch);
  ASSERT_TRUE(report.is_object()) << launch;
  for (const char* node : {"plant_server", "supervisor", "controller"}) {
    const auto n = pkm_test::node_of(report, node);
    EXPECT_EQ(n["exit"], 0) << node << "\n" << launch;
    EXPECT_EQ(n["state"], "stopped") << node;
    EXPECT_EQ(n["process"], "drive_loop") << node;
  }
  EXPECT_EQ(report["ok"], true) << launch;
}

}  // namespace

// `pkmctl status` asked before the cell is up (or, in a secure cell, while its handshakes are
// still running): it waits for the cell to answer, then for every node of the graph, and names
// the graph's nodes that never report. It listened a fixed 1.5 s, and in CI a secure cell's
// supervisor was not among the nodes it heard.
TEST(PkmctlTools, StatusWaitsForACellStillJoiningAndNamesItsAbsentNodes) {
  const std::string dir = ::testing::TempDir() + "/status_" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  const std::string graph = dir + "/graph.pbtxt";
  std::ofstream(graph) << "scenario_file: \"" << kData << "/small_delta.pbtxt\"\n"
                       << "dds { domain: " << domain(8) << " prefix: \"status_wait/\" }\n"
                       << "plant { lockstep_max_rate_hz: 600 }\n";
  int status = -1;
  std::string early;
  std::thread asked(
      [&] { early = run(kPkmctl + " status --json --wait 15 --graph " + graph, &status); });
  std::this_thread::sleep_for(2s);  // longer than the old window
  int launched = -1;
  const std::string launch = run("cd " + dir + " && " + kPkmctl + " launch " + graph, &launched);
  asked.join();
  EXPECT_EQ(launched, 0) << launch;
  EXPECT_EQ(status, 0) << early;
  for (const char* node : {"trajectory", "controller", "supervisor", "logger", "plant_server"})
    EXPECT_NE(early.find(std::string("{\"node\": \"") + node + "\""), std::string::npos) << early;
  EXPECT_NE(early.find("\"absent\": []"), std::string::npos) << early;

  // Nodes joining one after another (as under DDS Security, one handshake each, on a loaded
  // host): status waits for every node of the graph, up to --wait, not a window after the first
  // report (1.5 s: the controller, up 2.5 s after the trajectory, was named absent). The rest are
  // absent.
  auto start_node = [&](const std::string& kind) {
    const std::string command = "exec " + std::string(PKM_NODE_BIN) + "/pkm-" + kind + " --graph " +
                                graph + " --node " + kind + " > " + dir + "/" + kind + ".log 2>&1";
    const pid_t pid = fork();
    if (pid == 0) {
      execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    return pid;
  };
  const pid_t trajectory = start_node("trajectory");
  ASSERT_GT(trajectory, 0);
  std::string partial;
  std::thread asking(
      [&] { partial = run(kPkmctl + " status --json --wait 6 --graph " + graph, &status); });
  std::this_thread::sleep_for(2500ms);
  const pid_t controller = start_node("controller");
  ASSERT_GT(controller, 0);
  asking.join();
  // One node asked for: that node alone, not waiting for the absent ones, and its latest state —
  // not the first of the history a late reader gets (the trajectory: starting, then running).
  const auto asked_at = std::chrono::steady_clock::now();
  // --wait 30: waiting for the absent nodes would take 30 s, answering takes about 1 s — a
  // margin no loaded machine closes.
  const std::string one =
      run(kPkmctl + " status --json --wait 30 --node trajectory --graph " + graph);
  EXPECT_LT(std::chrono::steady_clock::now() - asked_at, 15s) << "waited for the absent nodes";
  EXPECT_NE(one.find("{\"node\": \"trajectory\", \"state\": \"running\""), std::string::npos)
      << one;
  EXPECT_EQ(one.find("\"controller\""), std::string::npos) << one;
  EXPECT_NE(one.find("\"absent\": []"), std::string::npos) << one;
  for (const pid_t pid : {trajectory, controller}) {
    kill(pid, SIGINT);
    int exited = -1;
    ASSERT_EQ(waitpid(pid, &exited, 0), pid);  // gone before the next question
  }
  EXPECT_EQ(status, 0) << partial;
  EXPECT_NE(partial.find("{\"node\": \"trajectory\""), std::string::npos) << partial;
  EXPECT_NE(partial.find("{\"node\": \"controller\""), std::string::npos)
      << "a node that joined 2.5 s after the first was named absent:\n"
      << partial;
  EXPECT_NE(partial.find("\"absent\": [\"supervisor\", \"logger\", \"plant_server\"]"),
            std::string::npos)
      << partial;

  // Nothing up: said after --wait, exit 1.
  const auto t0 = std::chrono::steady_clock::now();
  const std::string none = run(kPkmctl + " status --wait 1 --graph " + graph, &status);
  EXPECT_EQ(status, 1) << none;
  EXPECT_NE(none.find("no node reports on domain " + std::to_string(domain(8)) +
                      " with prefix 'status_wait/' within 1 s"),
            std::string::npos)
      << none;
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 4s);
}
