#pragma once
// Watches every network interface but loopback with tcpdump while a test runs DDS participants:
// any RTPS packet there means a configuration fell back to defaults (dds-notes.md). Shared by the
// runtime's two-process test and the whole-cell test. Needs tcpdump (scripts/setup installs it).
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

namespace pkm::testing {

/// Runs a shell command; its stdout and stderr.
inline std::string run(const std::string& command) {
  std::string out;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return out;
  char buf[512];
  while (fgets(buf, sizeof buf, pipe)) out += buf;
  pclose(pipe);
  return out;
}

class LoopbackWatch {
 public:
  /// Starts one capture per non-loopback interface, for at most `seconds`; returns once they
  /// listen. ok() is false (and why() says) when there is nothing to watch or no tcpdump.
  explicit LoopbackWatch(int seconds) {
    if (run("command -v tcpdump").empty()) {
      why_ = "tcpdump is required (scripts/setup installs it)";
      return;
    }
    const std::string list =
        run("ip -o link show | awk -F': ' '{print $2}' | cut -d@ -f1 | grep -v '^lo$'");
    for (std::size_t a = 0, b; a < list.size(); a = b + 1) {
      b = list.find('\n', a);
      if (b == std::string::npos) b = list.size();
      if (b > a) names_.push_back(list.substr(a, b - a));
    }
    if (names_.empty()) {
      why_ = "no non-loopback interface to watch";
      return;
    }
    outputs_.resize(names_.size());
    for (std::size_t i = 0; i < names_.size(); ++i)
      captures_.emplace_back([this, i, seconds] {
        // -c 1: the first packet ends the capture; otherwise the timeout does. Only RTPS (the
        // "RTPS" magic opening the UDP payload): the host's own DNS or NTP is not ours.
        outputs_[i] = run("timeout " + std::to_string(seconds) + " tcpdump -n -i " + names_[i] +
                          " -c 1 'udp and udp[8:4] = 0x52545053' 2>/dev/null");
      });
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // tcpdump is listening
  }
  ~LoopbackWatch() { finish(); }
  LoopbackWatch(const LoopbackWatch&) = delete;
  LoopbackWatch& operator=(const LoopbackWatch&) = delete;

  bool ok() const { return why_.empty(); }
  const std::string& why() const { return why_; }

  /// Waits for the captures to end; "" if no interface saw RTPS, else what was seen where.
  std::string finish() {
    for (auto& t : captures_) t.join();
    captures_.clear();
    std::string seen;
    for (std::size_t i = 0; i < outputs_.size(); ++i)
      if (outputs_[i].find("UDP") != std::string::npos)  // a packet line (stderr is mixed in)
        seen += "DDS traffic on " + names_[i] + ": " + outputs_[i];
    return seen;
  }

 private:
  std::string why_;
  std::vector<std::string> names_, outputs_;
  std::vector<std::thread> captures_;
};

}  // namespace pkm::testing
