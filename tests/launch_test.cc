// pkmctl launch end to end: a whole lockstep run, a second launch on the same domain/prefix
// refused, and Ctrl-C stopping every node within 2 s with the exit codes reported.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>

namespace {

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

// The /cyclone twin of a test (PKM_DDS_BACKEND=cyclone) may run at the same time: other domains.
int domain(int offset) {
  const char* backend = std::getenv("PKM_DDS_BACKEND");
  const int twin = backend && std::string(backend) == "cyclone" ? 60 : 0;
  return 120 + twin + (static_cast<int>(getpid()) * 3 + offset) % 40;
}

TEST(Launch, RunsTheWholeCellAndReportsEveryNode) {
  int status = -1;
  const std::string out =
      run("cd " + ::testing::TempDir() + " && " + kPkmctl + " launch --scenario " + kData +
              "/small_delta.pbtxt --json --domain " + std::to_string(domain(0)),
          &status);
  EXPECT_EQ(status, 0) << out;
  for (const char* node : {"trajectory", "controller", "supervisor", "logger", "plant_server"})
    EXPECT_NE(
        out.find(std::string("{\"node\": \"") + node + "\", \"exit\": 0, \"state\": \"stopped\""),
        std::string::npos)
        << out;
  EXPECT_NE(out.find("\"latency_us\": {\"count\": 2401"), std::string::npos) << out;
  EXPECT_NE(out.find("\"samples\": 2401"), std::string::npos) << out;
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
  EXPECT_NE(out.find("\"ok\": false"), std::string::npos) << out;
  EXPECT_NE(out.find("\"stop\": {\"node\": \"supervisor\""), std::string::npos) << out;
  EXPECT_NE(out.find("\"seq\": 500, \"reason\": 6, \"category\": 0"), std::string::npos)
      << out;  // REASON_NON_FINITE, category 0
  // The same run in words.
  const std::string text = run("cd " + ::testing::TempDir() + " && " + kPkmctl + " launch " +
                                   graph + " --domain " + std::to_string(domain(3)),
                               &status);
  EXPECT_EQ(status, 1) << text;
  EXPECT_NE(text.find(": STOPPED"), std::string::npos) << text;
  EXPECT_NE(text.find("stopped: category 0 by supervisor at cycle 500: non_finite"),
            std::string::npos)
      << text;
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
  std::printf("[figure] launch stopped %.3f s after SIGINT\n", stop_s);
  EXPECT_LT(stop_s, 2.0);
  EXPECT_EQ(WEXITSTATUS(first_status), 1);  // interrupted is not a success
  const std::string report = run("cat " + ::testing::TempDir() + "/first_launch.json");
  EXPECT_NE(report.find("\"interrupted\": true"), std::string::npos) << report;
  EXPECT_NE(report.find("{\"node\": \"plant_server\", \"exit\": "), std::string::npos) << report;
  EXPECT_EQ(run("pgrep -f '[n]odes/cell/.*--domain " + d + " '"), "") << "nodes left running";
}

}  // namespace
