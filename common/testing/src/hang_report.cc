// A test that hangs says where. CTest's TIMEOUT kills a hung test binary and shows what it had
// printed — here nothing after "[ RUN ]" (seen in CI: a realtime test killed after 300 s, no
// clue which call never returned, and its nodes' processes left running). With
// PKM_TEST_WATCHDOG_S set (tests/CMakeLists.txt sets it below each test's TIMEOUT), a test that
// runs longer prints, for the test process and every process it started: the command line, each
// thread's state and kernel wait channel, and (when gdb is installed) each thread's stack; then
// it kills those processes and fails the binary. It never retries and never passes a test.
#include "hang_report.h"

#include <gtest/gtest.h>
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

/// Each thread of `pid`: name, state and what the kernel says it waits in; then its stacks.
void describe(pid_t pid, bool with_gdb) {
  const std::string dir = "/proc/" + std::to_string(pid);
  std::fprintf(stderr, "[hang] process %d: %s\n", pid, command_line(pid).c_str());
  std::error_code ignored;
  for (const auto& task : std::filesystem::directory_iterator(dir + "/task", ignored)) {
    const std::string t = task.path().string();
    const std::string stat = first_line(t + "/stat");
    const auto close = stat.rfind(')');
    const char state =
        close != std::string::npos && close + 2 < stat.size() ? stat[close + 2] : '?';
    std::fprintf(stderr, "[hang]   thread %s %-16s state %c wchan %s\n",
                 task.path().filename().c_str(), first_line(t + "/comm").c_str(), state,
                 first_line(t + "/wchan").c_str());
  }
  if (!with_gdb) return;
  const std::string stacks = run("timeout 30 gdb -nx -batch -p " + std::to_string(pid) +
                                 " -ex 'set pagination off' -ex 'thread apply all bt 30' 2>&1 |"
                                 " grep -E '^(#|Thread )'");
  std::fprintf(stderr, "%s", stacks.c_str());
}

[[noreturn]] void report_and_exit(const std::string& test, int seconds) {
  std::fflush(stdout);
  std::fprintf(stderr,
               "[hang] %s still running after %d s (PKM_TEST_WATCHDOG_S): every process of the "
               "test, its threads and where they wait\n",
               test.c_str(), seconds);
  const bool with_gdb = std::system("command -v gdb >/dev/null 2>&1") == 0;
  const auto tree = process_tree(getpid());
  for (pid_t pid : tree) describe(pid, with_gdb);
  for (std::size_t i = 1; i < tree.size(); ++i) kill(tree[i], SIGKILL);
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
