#include "pkm/runtime/realtime.h"

#include <dirent.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/types.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace pkm::runtime {
namespace {

std::vector<pid_t> threads_of_this_process() {
  std::vector<pid_t> tids;
  if (DIR* d = opendir("/proc/self/task")) {
    while (dirent* e = readdir(d))
      if (e->d_name[0] != '.') tids.push_back(static_cast<pid_t>(std::atoi(e->d_name)));
    closedir(d);
  }
  if (tids.empty()) tids.push_back(0);  // at least the calling thread
  return tids;
}

}  // namespace

std::string apply_realtime_scheduling(const RealtimeOptions& o) {
  std::string error;
  auto fail = [&](const std::string& what) {
    if (!error.empty()) error += "; ";
    error += what + ": " + std::strerror(errno);
  };
  if (o.lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) fail("mlockall");
  cpu_set_t set;
  CPU_ZERO(&set);
  if (o.cpu >= 0) CPU_SET(o.cpu, &set);
  sched_param param{};
  param.sched_priority = o.priority;
  // The calling thread first (every thread created from now on inherits it), then the others.
  const std::vector<pid_t> threads =
      o.this_thread_only ? std::vector<pid_t>{0} : threads_of_this_process();
  for (pid_t tid : threads) {
    if (o.priority > 0 && sched_setscheduler(tid, SCHED_FIFO, &param) != 0) {
      fail("SCHED_FIFO " + std::to_string(o.priority) + " (thread " + std::to_string(tid) + ")");
      break;
    }
    if (o.cpu >= 0 && sched_setaffinity(tid, sizeof set, &set) != 0) {
      fail("affinity to CPU " + std::to_string(o.cpu));
      break;
    }
  }
  return error;
}

std::string apply_realtime_scheduling(int priority, int cpu) {
  RealtimeOptions o;
  o.priority = priority;
  o.cpu = cpu;
  return apply_realtime_scheduling(o);
}

std::string apply_realtime_scheduling_from_string(const std::string& setting) {
  if (setting.empty()) return {};
  const char* text = setting.c_str();
  RealtimeOptions o;
  char* end = nullptr;
  o.priority = static_cast<int>(std::strtol(text, &end, 10));
  if (end && *end == ':') o.cpu = static_cast<int>(std::strtol(end + 1, &end, 10));
  if (end == text || (end && *end)) return "'" + setting + "': expected PRIORITY or PRIORITY:CPU";
  if (o.priority < 0 || o.priority > 99) return "'" + setting + "': priority 0..99";
  if (o.priority == 0 && o.cpu < 0) return {};
  return apply_realtime_scheduling(o);
}

std::string apply_realtime_scheduling_from_env() {
  const char* env = std::getenv("PKM_RT");
  return env ? apply_realtime_scheduling_from_string(env) : std::string();
}

}  // namespace pkm::runtime
