// pkmctl launch: starts this host's nodes of the cell (today: trajectory, controller,
// supervisor, plant_server from one scenario file, in lockstep), shows progress from the state
// topic, stops them at the end or on Ctrl-C, and reports every node's exit code.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <pkm/msg/pkm_msgs.h>

#include "commands.h"
#include "pkm/runtime/node_loop.h"
#include "pkm/scenarios/scenario.h"
#include "pkm/scenarios/text_proto.h"

namespace pkmctl {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

struct Child {
  std::string name;
  pid_t pid = -1;
  int status = -1;  // exit code, or 128 + signal
  bool done = false;
};

fs::path node_dir() {
  if (const char* env = std::getenv("PKM_NODE_DIR"); env && *env) return env;
  const fs::path self = fs::read_symlink("/proc/self/exe").parent_path();
  if (fs::exists(self / "plant_server")) return self;          // installed: one bindir
  return self.parent_path().parent_path() / "nodes" / "cell";  // the build tree
}

pid_t spawn(const fs::path& exe, const std::vector<std::string>& args, const fs::path& out,
            const fs::path& err) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  setpgid(0, 0);  // its own process group: Ctrl-C reaches pkmctl, which stops the nodes in order
  const int o = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int e = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  dup2(o, 1);
  dup2(e, 2);
  std::vector<char*> argv;
  std::string exe_s = exe.string();
  argv.push_back(exe_s.data());
  std::vector<std::string> copy = args;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  execv(exe_s.c_str(), argv.data());
  std::fprintf(stderr, "cannot start %s: %s\n", exe_s.c_str(), std::strerror(errno));
  _exit(127);
}

void reap(std::vector<Child>& children) {
  for (auto& c : children) {
    if (c.done) continue;
    int status = 0;
    if (waitpid(c.pid, &status, WNOHANG) == c.pid) {
      c.done = true;
      c.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
  }
}

bool all_done(const std::vector<Child>& children) {
  for (const auto& c : children)
    if (!c.done) return false;
  return true;
}

void stop_all(std::vector<Child>& children, std::chrono::milliseconds grace) {
  for (auto& c : children)
    if (!c.done) kill(c.pid, SIGTERM);
  const auto until = std::chrono::steady_clock::now() + grace;
  while (!all_done(children) && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(10ms);
    reap(children);
  }
  for (auto& c : children)
    if (!c.done) kill(c.pid, SIGKILL);
  while (!all_done(children)) {
    std::this_thread::sleep_for(10ms);
    reap(children);
  }
}

}  // namespace

int launch_command(const std::vector<std::string_view>& args) {
  std::string file, prefix = "cell/";
  int domain = 0, controller = 0;
  bool json = false;
  std::string mode = "lockstep";
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string a(args[i]);
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw pkm::scenarios::ConfigError("option " + a + " needs a value");
      return std::string(args[++i]);
    };
    if (a == "--domain")
      domain = std::stoi(value());
    else if (a == "--prefix")
      prefix = value();
    else if (a == "--controller")
      controller = std::stoi(value());
    else if (a == "--json")
      json = true;
    else if (a == "--mode")
      mode = value();
    else if (!a.empty() && a[0] != '-' && file.empty())
      file = a;
    else
      throw pkm::scenarios::ConfigError("unexpected argument '" + a + "' (see pkmctl help)");
  }
  if (file.empty()) throw pkm::scenarios::ConfigError("expected a scenario FILE (see pkmctl help)");
  const auto scenario = pkm::scenarios::Scenario::load(file);  // fail fast, with file:line:column
  if (controller < 0 || controller >= scenario.spec().controller_size())
    throw pkm::scenarios::ConfigError(
        "--controller " + std::to_string(controller) + ": the scenario has " +
        std::to_string(scenario.spec().controller_size()) + " controller(s)");
  // One cell per domain and prefix on this host: two plants must never fight over the topics.
  const fs::path lock_path =
      fs::temp_directory_path() / ("pkm-cell-" + std::to_string(domain) + "-" +
                                   std::to_string(std::hash<std::string>{}(prefix)) + ".lock");
  const int lock = open(lock_path.c_str(), O_RDWR | O_CREAT, 0644);
  if (lock < 0 || flock(lock, LOCK_EX | LOCK_NB) != 0) {
    std::ifstream holder(lock_path);
    std::string pid;
    std::getline(holder, pid);
    std::fprintf(
        stderr,
        "pkmctl launch: a cell is already running on domain %d with prefix '%s' (pkmctl pid %s); "
        "stop it or choose another --domain/--prefix\n",
        domain, prefix.c_str(), pid.c_str());
    return 2;
  }
  (void)ftruncate(lock, 0);
  const std::string me = std::to_string(getpid()) + "\n";
  (void)write(lock, me.data(), me.size());

  const fs::path dir = node_dir();
  const auto stamp = std::chrono::system_clock::now().time_since_epoch() / 1ms;
  const fs::path run_dir =
      fs::path("runs") / (scenario.spec().name() + "-" + std::to_string(stamp));
  fs::create_directories(run_dir);
  if (mode != "lockstep" && mode != "realtime")
    throw pkm::scenarios::ConfigError("--mode must be lockstep or realtime, not '" + mode + "'");
  const std::vector<std::string> common = {"--scenario", fs::absolute(file).string(),
                                           "--domain",   std::to_string(domain),
                                           "--prefix",   prefix,
                                           "--mode",     mode};
  const std::string id = "c" + std::to_string(controller);
  struct Spec {
    std::string name;
    std::vector<std::string> extra;
  };
  const std::vector<Spec> specs = {
      {"trajectory", {}},
      {"controller", {"--controller", std::to_string(controller), "--id", id}},
      {"supervisor", {"--id", id}},
      {"logger", {"--record", (run_dir / "run.mcap").string()}},
      // controller, trajectory, logger and pkmctl read the state: start when all are there
      {"plant_server",
       {"--record", (run_dir / "applied_efforts.csv").string(), "--state-readers", "4"}}};

  // pkmctl's own participant watches the state topic for progress.
  pkm::runtime::NodeLoop loop;
  loop.handle_shutdown_signals();
  std::vector<Child> children;
  for (const auto& s : specs) {
    std::vector<std::string> a = common;
    a.insert(a.end(), s.extra.begin(), s.extra.end());
    children.push_back(
        {s.name, spawn(dir / s.name, a, run_dir / (s.name + ".out"), run_dir / (s.name + ".log"))});
  }
  pkm::runtime::Participant participant({"pkmctl", "", "pkm_loopback", domain, prefix, 1.0});
  pkm::runtime::Reader<pkm::msg::JointState> states(participant, "state",
                                                    pkm::runtime::TopicKind::kState);
  loop.watch(states);
  const double rate = scenario.rate_hz();
  const auto start = std::chrono::steady_clock::now();
  long long cycle = -1;
  pkm::msg::JointState st;
  bool interrupted = false;
  auto last_print = start;
  const bool tty = isatty(2);
  while (true) {
    loop.wait(100ms);
    while (states.take(st)) cycle = std::max<long long>(cycle, static_cast<long long>(st.seq()));
    (void)loop.drain_events();
    reap(children);
    const auto now = std::chrono::steady_clock::now();
    // Progress: rewritten in place on a terminal, a line every 2 s into a log.
    if (!json && now - last_print > (tty ? 500ms : 2000ms)) {
      const double s = std::chrono::duration<double>(now - start).count();
      std::fprintf(stderr, "%s%s: cycle %lld, %.0f cycles/s, %.1f s simulated in %.1f s%s",
                   tty ? "\r" : "", scenario.spec().name().c_str(), cycle,
                   cycle / std::max(s, 1e-9), cycle / rate, s, tty ? "   " : "\n");
      last_print = now;
    }
    if (loop.stopped()) {  // Ctrl-C / SIGTERM: stop every node within 2 s
      interrupted = true;
      stop_all(children, 1500ms);
      break;
    }
    if (children.back().done) {  // the plant finished (or failed): the others end with it
      const auto until = std::chrono::steady_clock::now() + 3s;
      while (!all_done(children) && std::chrono::steady_clock::now() < until) {
        std::this_thread::sleep_for(20ms);
        reap(children);
      }
      stop_all(children, 1s);
      break;
    }
  }
  if (!json && tty) std::fprintf(stderr, "\n");
  std::ifstream plant_out(run_dir / "plant_server.out");
  std::string summary((std::istreambuf_iterator<char>(plant_out)),
                      std::istreambuf_iterator<char>());
  while (!summary.empty() && (summary.back() == '\n' || summary.back() == ' ')) summary.pop_back();
  bool ok = !interrupted;
  for (const auto& c : children) ok = ok && c.status == 0;
  if (json) {
    std::printf(
        "{\"scenario\": \"%s\", \"run_dir\": \"%s\", \"interrupted\": %s, \"ok\": %s, \"nodes\": [",
        scenario.spec().name().c_str(), run_dir.c_str(), interrupted ? "true" : "false",
        ok ? "true" : "false");
    for (std::size_t i = 0; i < children.size(); ++i)
      std::printf("%s{\"node\": \"%s\", \"exit\": %d}", i ? ", " : "", children[i].name.c_str(),
                  children[i].status);
    std::printf("], \"plant\": %s}\n", summary.empty() ? "null" : summary.c_str());
  } else {
    std::printf("cell %s (%s, %s, controller %s): %s\n", scenario.spec().name().c_str(),
                scenario.spec().robot().c_str(), mode.c_str(), id.c_str(),
                interrupted ? "interrupted" : "finished");
    for (const auto& c : children) std::printf("  %-12s exit %d\n", c.name.c_str(), c.status);
    std::printf("  plant: %s\n  logs: %s\n", summary.c_str(), run_dir.c_str());
  }
  close(lock);
  return ok ? 0 : 1;
}

}  // namespace pkmctl
