#pragma once
// What the cell's process-level tests share: run a command, write a graph file, start the
// nodes of a graph (each a real process), and read the plant's per-cycle record.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace pkm::cell::testing {

inline const std::string kBin = PKM_CELL_BIN_DIR;
inline const std::string kData = PKM_TEST_DATA_DIR;
inline const std::string kScenarios = std::string(PKM_TEST_DATA_DIR) + "/../../files";

#ifdef PKM_MY_PD_PLUGIN
/// The example's plugin law (examples/controller_plugin, my_pd) the tests load: this build's, or
/// $PKM_MY_PD_PLUGIN — the installed-package test's, built against the installed prefix alone.
inline std::string my_pd_plugin() {
  const char* env = std::getenv("PKM_MY_PD_PLUGIN");
  return env && *env ? env : PKM_MY_PD_PLUGIN;
}
#endif

/// A node program's path from its kind's name: "plant_server" → the build tree's
/// pkm-plant-server, "pkm_process" → pkm-process (scenarios::program_name).
inline std::string program(std::string kind) {
  if (kind.rfind("pkm_", 0) == 0) kind = kind.substr(4);
  for (char& c : kind)
    if (c == '_') c = '-';
  return kBin + "/pkm-" + kind;
}
/// `command` ("plant_server --record X") with its first word made the program's path.
inline std::string program_command(const std::string& command) {
  const auto space = command.find(' ');
  return program(command.substr(0, space)) +
         (space == std::string::npos ? std::string() : command.substr(space));
}

/// Runs `command` through the shell; its standard output.
inline std::string run(const std::string& command) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return out;
  char buf[1024];
  while (fgets(buf, sizeof buf, pipe)) out += buf;
  pclose(pipe);
  return out;
}

inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A fresh folder for one test's files.
inline std::string test_dir(const std::string& name) {
  const std::string dir =
      std::string(::testing::TempDir()) + "/" + name + "_" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// A private DDS domain per test and process (tests of one binary run one at a time).
inline int private_domain(int slot) {
  return 10 + (static_cast<int>(getpid()) * 7 + slot) % 200;
}

/// A graph file for `scenario` on a private domain and prefix, plus `extra` graph text; with no
/// `node` entries in `extra`, the default nodes (trajectory, controller, supervisor, logger,
/// plant_server).
/// The topic prefix also names the backend (PKM_DDS_BACKEND, the /cyclone twins of these
/// tests): a test and its twin running at once on one domain never share a topic.
/// `dds_extra`: more fields of the graph's `dds { }` (e.g. its security directory).
/// The topic prefix write_graph gives a graph of `prefix`.
inline std::string graph_topic_prefix(const std::string& prefix) {
  const char* backend = std::getenv("PKM_DDS_BACKEND");
  return prefix + (backend && *backend ? std::string(backend) + "/" : "");
}

inline std::string write_graph(const std::string& dir, const std::string& scenario, int domain,
                               const std::string& prefix, const std::string& extra = {},
                               const std::string& dds_extra = {}) {
  const std::string path = dir + "/graph.pbtxt";
  const std::string topics = graph_topic_prefix(prefix);
  std::ofstream(path) << "scenario_file: \"" << scenario << "\"\n"
                      << "dds { domain: " << domain << " prefix: \"" << topics << "\" " << dds_extra
                      << " }\n"
                      << extra << "\n";
  return path;
}

/// A node process started in the background (its stderr in `log`).
struct Process {
  pid_t pid = -1;
  int status = -1;
  Process(const std::string& command, const std::string& log) {
    pid = fork();
    if (pid == 0) {
      setpgid(0, 0);
      execl("/bin/sh", "sh", "-c", ("exec " + command + " >" + log + ".out 2>" + log).c_str(),
            nullptr);
      _exit(127);
    }
  }
  Process(Process&& o) noexcept : pid(o.pid), status(o.status) { o.pid = -1; }
  Process& operator=(Process&&) = delete;
  Process(const Process&) = delete;
  // A test that ends early (a failed ASSERT) must not leave its nodes behind: seen, a logger
  // still running minutes after its test, on the DDS domain of the next one.
  ~Process() {
    if (pid > 0 && status < 0) {
      kill(-pid, SIGKILL);
      wait();
    }
  }
  int wait() {
    if (pid > 0 && status < 0) {
      int s = 0;
      waitpid(pid, &s, 0);
      status = WIFEXITED(s) ? WEXITSTATUS(s) : 128 + WTERMSIG(s);
    }
    return status;
  }
  void signal(int sig) const { kill(pid, sig); }
};

/// One row of the plant's record (plant_server --record).
struct Row {
  long long k = 0;
  bool fresh = true;
  double latency_ns = -1;
  int mode = -1;  ///< msg::CommandMode of the command, −1 if none arrived
  std::vector<double> commanded, applied, X;
};

inline std::vector<Row> read_record(const std::string& path, int n, int m) {
  std::vector<Row> rows;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == 'k') continue;  // the header
    std::vector<double> v;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) v.push_back(std::stod(c));
    if (static_cast<int>(v.size()) != 4 + 2 * n + m) continue;  // a torn last line
    Row r;
    r.k = static_cast<long long>(v[0]);
    r.fresh = v[1] != 0;
    r.latency_ns = v[2];
    r.mode = static_cast<int>(v[3]);
    r.commanded.assign(v.begin() + 4, v.begin() + 4 + n);
    r.applied.assign(v.begin() + 4 + n, v.begin() + 4 + 2 * n);
    r.X.assign(v.begin() + 4 + 2 * n, v.end());
    rows.push_back(r);
  }
  return rows;
}

}  // namespace pkm::cell::testing
