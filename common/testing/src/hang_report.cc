// A test that hangs says where. CTest's TIMEOUT kills a hung test binary and shows what it had
// printed — here nothing after "[ RUN ]" (seen in CI: a realtime test killed after 300 s, no
// clue which call never returned, and its nodes' processes left running). With
// PKM_TEST_WATCHDOG_S set (tests/CMakeLists.txt sets it below each test's TIMEOUT), a test that
// runs longer prints, for the test process and every process it started: the command line, each
// thread's state and kernel wait channel, and (when gdb is installed) each thread's stack; then
// it kills those processes and fails the binary. It never retries and never passes a test.
#include "hang_report.h"

#include <gtest/gtest.h>
#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace pkm::testing {
namespace {

std::string first_line(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

std::string command_line(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/cmdline");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (char& c : text)
    if (c == '\0') c = ' ';
  return text;
}

/// The parent of `pid` from /proc/PID/stat (the field after the parenthesised name), or −1.
pid_t parent_of(pid_t pid) {
  const std::string stat = first_line("/proc/" + std::to_string(pid) + "/stat");
  const auto close = stat.rfind(')');
  if (close == std::string::npos) return -1;
  std::istringstream rest(stat.substr(close + 2));
  char state = 0;
  pid_t ppid = -1;
  rest >> state >> ppid;
  return ppid;
}

/// `root` and every process below it, parents first.
std::vector<pid_t> process_tree(pid_t root) {
  std::vector<pid_t> all;
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename();
    if (name.find_first_not_of("0123456789") == std::string::npos) all.push_back(std::stoi(name));
  }
  std::vector<pid_t> tree{root};
  for (std::size_t i = 0; i < tree.size(); ++i)
    for (pid_t p : all)
      if (parent_of(p) == tree[i]) tree.push_back(p);
  return tree;
}

std::string run(const std::string& command) {
  std::string out;
  if (FILE* pipe = popen(command.c_str(), "r")) {
    char buf[512];
    while (fgets(buf, sizeof buf, pipe)) out += buf;
    pclose(pipe);
  }
  return out;
}

/// The fields of /proc/PID/task/TID/stat after the parenthesised name (index 0: the state).
std::vector<std::string> stat_fields(const std::string& task_dir) {
  const std::string stat = first_line(task_dir + "/stat");
  const auto close = stat.rfind(')');
  std::vector<std::string> fields;
  if (close == std::string::npos) return fields;
  std::istringstream rest(stat.substr(close + 2));
  for (std::string f; rest >> f;) fields.push_back(f);
  return fields;
}

struct ThreadSample {
  std::string dir;  // /proc/PID/task/TID
  long long ticks = 0;
};

/// Every thread of the processes in `tree`, with its CPU time so far (user + system, ticks).
std::vector<ThreadSample> threads_of(const std::vector<pid_t>& tree) {
  std::vector<ThreadSample> out;
  for (pid_t pid : tree) {
    std::error_code ignored;
    for (const auto& task :
         std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/task", ignored)) {
      const auto f = stat_fields(task.path().string());
      out.push_back(
          {task.path().string(), f.size() > 12 ? std::stoll(f[11]) + std::stoll(f[12]) : 0});
    }
  }
  return out;
}

/// Each thread: name, state, what the kernel says it waits in, its scheduling (policy, RT
/// priority, CPU) and its share of a CPU over the last second — a thread of high SCHED_FIFO
/// priority spinning on a CPU starves every other thread pinned there (they show as runnable,
/// 0 %), and no signal, not even SIGKILL, takes effect in a thread that never runs.
void describe_threads(const std::vector<pid_t>& tree) {
  const auto before = threads_of(tree);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const double hz = static_cast<double>(sysconf(_SC_CLK_TCK));
  pid_t shown = -1;
  for (const auto& t : before) {
    const auto f = stat_fields(t.dir);
    if (f.size() <= 38) continue;
    const pid_t pid =
        std::stoi(std::filesystem::path(t.dir).parent_path().parent_path().filename());
    if (pid != shown)
      std::fprintf(stderr, "[hang] process %d: %s\n", pid, command_line(pid).c_str()), shown = pid;
    const long long now = std::stoll(f[11]) + std::stoll(f[12]);
    const char* policy = f[38] == "1" ? "FIFO" : f[38] == "2" ? "RR" : "OTHER";
    std::fprintf(stderr, "[hang]   thread %s %-16s state %s %s %s CPU %s %3.0f %% wchan %s\n",
                 std::filesystem::path(t.dir).filename().c_str(),
                 first_line(t.dir + "/comm").c_str(), f[0].c_str(), policy, f[37].c_str(),
                 f[36].c_str(), 100.0 * static_cast<double>(now - t.ticks) / hz,
                 first_line(t.dir + "/wchan").c_str());
  }
}

/// Every real-time thread of the processes in `tree` to SCHED_OTHER: the starved ones run
/// again, so that gdb can stop them (it waits for each to stop) and SIGKILL ends them.
void demote(const std::vector<pid_t>& tree) {
  const sched_param none{0};
  for (const auto& t : threads_of(tree)) {
    const auto f = stat_fields(t.dir);
    if (f.size() > 38 && f[38] != "0")
      sched_setscheduler(std::stoi(std::filesystem::path(t.dir).filename()), SCHED_OTHER, &none);
  }
}

void stacks(pid_t pid) {
  std::fprintf(stderr, "[hang] stacks of process %d:\n", pid);
  const std::string out = run("timeout 8 gdb -nx -batch -p " + std::to_string(pid) +
                              " -ex 'set pagination off' -ex 'thread apply all bt 30' 2>&1 |"
                              " grep -E '^(#|Thread )'");
  std::fprintf(stderr, "%s", out.c_str());
}

[[noreturn]] void report_and_exit(const std::string& test, int seconds) {
  std::fflush(stdout);
  std::fprintf(stderr,
               "[hang] %s still running after %d s (PKM_TEST_WATCHDOG_S): every process of the "
               "test, its threads, their scheduling and CPU use, where they wait\n",
               test.c_str(), seconds);
  const auto tree = process_tree(getpid());
  describe_threads(tree);
  const std::vector<pid_t> children(tree.begin() + 1, tree.end());
  demote(children);
  std::fprintf(stderr, "[hang] every real-time thread of its processes set to SCHED_OTHER\n");
  if (std::system("command -v gdb >/dev/null 2>&1") == 0) {
    for (pid_t pid : children) stacks(pid);  // the processes it started first: then the test
    stacks(getpid());
  }
  for (pid_t pid : children) kill(pid, SIGKILL);
  std::fprintf(stderr, "[hang] %s FAILED: hung (the processes it started are killed)\n",
               test.c_str());
  std::fflush(stderr);
  std::_Exit(1);
}

class HangWatchdog final : public ::testing::EmptyTestEventListener {
 public:
  explicit HangWatchdog(int seconds) : seconds_(seconds), thread_([this] { watch(); }) {}
  ~HangWatchdog() override {
    {
      std::lock_guard<std::mutex> l(mutex_);
      quit_ = true;
    }
    changed_.notify_all();
    thread_.join();
  }
  void OnTestStart(const ::testing::TestInfo& info) override {
    std::lock_guard<std::mutex> l(mutex_);
    test_ = std::string(info.test_suite_name()) + "." + info.name();
    deadline_ = std::chrono::steady_clock::now() + std::chrono::seconds(seconds_);
    armed_ = true;
    changed_.notify_all();
  }
  void OnTestEnd(const ::testing::TestInfo&) override {
    std::lock_guard<std::mutex> l(mutex_);
    armed_ = false;
    changed_.notify_all();
  }

 private:
  void watch() {
    std::unique_lock<std::mutex> l(mutex_);
    while (!quit_) {
      if (!armed_) {
        changed_.wait(l);
        continue;
      }
      if (changed_.wait_until(l, deadline_) == std::cv_status::timeout && armed_ &&
          std::chrono::steady_clock::now() >= deadline_)
        report_and_exit(test_, seconds_);
    }
  }

  const int seconds_;
  std::mutex mutex_;
  std::condition_variable changed_;
  bool armed_ = false, quit_ = false;
  std::string test_;
  std::chrono::steady_clock::time_point deadline_;
  std::thread thread_;
};

}  // namespace

void install_hang_watchdog() {
  const char* value = std::getenv("PKM_TEST_WATCHDOG_S");
  const int seconds = value ? std::atoi(value) : 0;
  if (seconds <= 0) return;
  // gtest owns (and deletes) the listener.
  ::testing::UnitTest::GetInstance()->listeners().Append(new HangWatchdog(seconds));
}

}  // namespace pkm::testing
