// pkm-process: hosts a graph's `process` section, several nodes in one process (README.md).
#include <pthread.h>
#include <csignal>
#include <cstdio>
#include <thread>

#include "component_host.h"
#include "process_options.h"

namespace {
using namespace std::chrono_literals;

// SIGINT/SIGTERM blocked here, before any thread exists (every thread inherits the mask), and
// turned by a thread of their own — no work in a handler — into the host's shutdown (the robot
// to rest first), a second one into a stop of every component at once.
std::thread stop_on_signals(pkm::host::ComponentHost& host) {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  return std::thread([&host, set] {
    int signal = 0;
    sigwait(&set, &signal);
    host.request_shutdown();
    sigwait(&set, &signal);
    host.request_stop();
  });
}
}  // namespace

int main(int argc, char** argv) {
  const auto options = pkm::host::parse_process_options(argc, argv);
  std::vector<pkm::cell::NodeLaunch> launches;
  try {  // fail fast, with file:line:column, before any component starts
    const auto graph =
        std::make_shared<const pkm::scenarios::Graph>(pkm::scenarios::Graph::load(options.graph));
    launches = pkm::host::launches_of(options, graph);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pkm-process: %s\n", e.what());
    return 2;
  }
  pkm::host::ComponentHost host(std::move(launches));
  std::thread signals = stop_on_signals(host);
  signals.detach();  // it ends with the process (sigwait has no timeout)
  const int code = host.run(3s);
  std::fflush(nullptr);
  std::_Exit(code);  // a component left behind (hung) must not hold the process
}
