#pragma once
// Cell machines on this machine: one network namespace per host, joined by a bridge that lives
// in a namespace of its own. The namespaces have their loopback and one veth ("cell0") with the
// host's address, and nothing else: no link to the machine's own namespace, no default route, so
// nothing a test runs in them can reach any other address. Made by the test (needs root and
// iproute2), removed with it; stale ones of dead test processes are removed first.
#include <signal.h>
#include <unistd.h>

#include <map>
#include <memory>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "cell_harness.h"

namespace pkm::cell::testing {

/// What tcpdump saw on one host's interface: RTPS packets and their addresses.
struct Capture {
  int packets = 0;
  int sent = 0, received = 0;  ///< from / to the host's own address
  std::set<std::string> sources, destinations;
};

class NetnsHosts {
 public:
  /// Hosts `names` get 10.77.0.1, .2, … on their cell0 (the three-host graphs' addresses).
  explicit NetnsHosts(const std::vector<std::string>& names)
      : tag_("pkm" + std::to_string(getpid())) {
    remove_stale();
    if (getuid() != 0) {
      why_ = "network namespaces need root";
      return;
    }
    std::string script = "set -e; ip netns add " + bridge() + "; ip -n " + bridge() +
                         " link add br0 type bridge; ip -n " + bridge() + " link set br0 up; ";
    for (std::size_t i = 0; i < names.size(); ++i) {
      const std::string ns = tag_ + names[i], address = "10.77.0." + std::to_string(i + 1);
      hosts_[names[i]] = {ns, address};
      // IPv6 off: a test's captures hold only what the cell sends.
      script += "ip netns add " + ns + "; ip netns exec " + ns +
                " sysctl -qw net.ipv6.conf.all.disable_ipv6=1 net.ipv6.conf.default.disable_ipv6=1;"
                " ip -n " +
                ns + " link set lo up; ip -n " + ns + " link add cell0 type veth peer name v" +
                names[i] + " netns " + bridge() + "; ip -n " + bridge() + " link set v" + names[i] +
                " master br0; ip -n " + bridge() + " link set v" + names[i] + " up; ip -n " + ns +
                " addr add " + address + "/24 dev cell0; ip -n " + ns + " link set cell0 up; ";
    }
    const std::string out = run("sh -c '" + script + "' 2>&1; echo rc=$?");
    if (out.find("rc=0") == std::string::npos) why_ = "cannot make the namespaces: " + out;
  }
  ~NetnsHosts() {
    captures_.clear();
    for (const auto& [name, h] : hosts_) run("ip netns del " + h.ns + " 2>/dev/null");
    run("ip netns del " + bridge() + " 2>/dev/null");
  }
  NetnsHosts(const NetnsHosts&) = delete;
  NetnsHosts& operator=(const NetnsHosts&) = delete;

  bool ok() const { return why_.empty(); }
  const std::string& why() const { return why_; }
  const std::string& address(const std::string& host) const { return hosts_.at(host).address; }
  const std::string& ns(const std::string& host) const { return hosts_.at(host).ns; }
  /// The prefix that runs a command on `host`.
  std::string exec(const std::string& host) const { return "ip netns exec " + ns(host) + " "; }
  /// The host's routes (the test checks there is none beyond the cell network).
  std::string routes(const std::string& host) const { return run("ip -n " + ns(host) + " route"); }
  /// Cuts (`up` false) or heals the host's only link.
  void set_link(const std::string& host, bool up) const {
    run("ip -n " + ns(host) + " link set cell0 " + (up ? "up" : "down"));
  }

  /// Starts watching every host's cell0 for RTPS (tcpdump, one per namespace).
  void start_captures(const std::string& dir) {
    for (const auto& [name, h] : hosts_)
      captures_.emplace(name,
                        std::make_unique<Process>(
                            exec(name) + "tcpdump -n -l -i cell0 'udp and udp[8:4] = 0x52545053'",
                            dir + "/tcpdump_" + name + ".log"));
    dir_ = dir;
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // listening
  }
  /// Stops the captures; what each saw.
  std::map<std::string, Capture> finish_captures() {
    for (auto& [name, p] : captures_) {
      p->signal(SIGINT);
      p->wait();
    }
    std::map<std::string, Capture> out;
    const std::regex line(R"(IP (\d+\.\d+\.\d+\.\d+)\.\d+ > (\d+\.\d+\.\d+\.\d+)\.\d+: UDP)");
    for (const auto& [name, p] : captures_) {
      Capture c;
      std::istringstream text(read_text(dir_ + "/tcpdump_" + name + ".log.out"));
      for (std::string l; std::getline(text, l);) {
        std::smatch m;
        if (!std::regex_search(l, m, line)) continue;
        ++c.packets;
        c.sources.insert(m[1]);
        c.destinations.insert(m[2]);
        c.sent += m[1] == address(name);
        c.received += m[2] == address(name);
      }
      out[name] = c;
    }
    captures_.clear();
    return out;
  }

 private:
  struct Host {
    std::string ns, address;
  };
  std::string bridge() const { return tag_ + "br"; }
  // Namespaces of test processes that died before their destructor ran.
  static void remove_stale() {
    const std::string list = run("ip netns list 2>/dev/null");
    const std::regex ours(R"(^pkm(\d+)(\S+))");
    std::istringstream in(list);
    for (std::string l; std::getline(in, l);) {
      std::smatch m;
      if (!std::regex_search(l, m, ours)) continue;
      const pid_t pid = std::stoi(m[1]);
      if (kill(pid, 0) != 0) run("ip netns del pkm" + std::string(m[1]) + std::string(m[2]));
    }
  }
  std::string tag_, why_, dir_;
  std::map<std::string, Host> hosts_;
  std::map<std::string, std::unique_ptr<Process>> captures_;
};

}  // namespace pkm::cell::testing
