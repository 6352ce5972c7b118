// pkmctl status | stop [--category 0|1|2] | reset | swap ID [--at-cycle N]: the operator's side of
// a running cell, over the status topic and the request/reply topics (the supervisor carries stops,
// resets and controller swaps out).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <pkm/msg/pkm_msgs.h>

#include "cell_target.h"
#include "commands.h"
#include "pkm/config/text_proto.h"
#include "pkm/runtime/node_loop.h"
#include "pkm/scenarios/graph.h"

namespace pkmctl {
namespace {

using namespace std::chrono_literals;

struct Target : CellTarget {
  int category = 1;
  bool json = false;
  std::uint64_t at_cycle = 0;  // swap: from this state on (0: now)
  double wait_s = 5.0;         // status: how long to wait for every node's report
  std::string node;            // status --node: wait for (and show) this node only
};

enum class Takes { kNothing, kCategory, kAtCycle, kWait };

Target parse(std::vector<std::string_view> args, Takes takes = Takes::kNothing) {
  Target t;
  static_cast<CellTarget&>(t) = parse_cell_target(args);
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string a(args[i]);
    if (a == "--json") {
      t.json = true;
    } else if (takes == Takes::kAtCycle && a == "--at-cycle") {
      if (i + 1 >= args.size()) throw pkm::config::ConfigError("option " + a + " needs a value");
      const std::string v(args[++i]);
      char* end = nullptr;
      const unsigned long long n = std::strtoull(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || v[0] == '-' || n == 0)
        throw pkm::config::ConfigError("--at-cycle must be a cycle number > 0, not '" + v + "'");
      t.at_cycle = n;
    } else if (takes == Takes::kWait && a == "--wait") {
      if (i + 1 >= args.size()) throw pkm::config::ConfigError("option " + a + " needs a value");
      const std::string v(args[++i]);
      char* end = nullptr;
      t.wait_s = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0' || !(t.wait_s > 0 && t.wait_s <= 600))
        throw pkm::config::ConfigError("--wait must be seconds in (0, 600], not '" + v + "'");
    } else if (takes == Takes::kWait && a == "--node") {
      if (i + 1 >= args.size()) throw pkm::config::ConfigError("option " + a + " needs a value");
      t.node = std::string(args[++i]);
      if (t.graph) {
        const auto& nodes = t.graph->nodes();
        if (std::none_of(nodes.begin(), nodes.end(),
                         [&](const auto& n) { return n.name == t.node; }))
          throw pkm::config::ConfigError("--node: the graph has no node '" + t.node + "'");
      }
    } else if (takes == Takes::kCategory && a == "--category") {
      if (i + 1 >= args.size()) throw pkm::config::ConfigError("option " + a + " needs a value");
      const std::string v(args[++i]);
      if (v != "0" && v != "1" && v != "2")
        throw pkm::config::ConfigError("--category must be 0, 1 or 2, not '" + v + "'");
      t.category = std::stoi(v);
    } else {
      throw pkm::config::ConfigError("unexpected argument '" + a + "' (see pkmctl help)");
    }
  }
  return t;
}

const char* state_name(pkm::msg::NodeState s) {
  static const char* names[] = {"starting", "ready",    "running", "standby",
                                "holding",  "stopping", "stopped", "fault"};
  const auto i = static_cast<unsigned>(s);
  return i < 8 ? names[i] : "unknown";
}

// The request on record: every node of the graph reads requests, a logger twice (its recorder),
// and each matches a participant new to the cell in its own time — under DDS Security after its
// own handshake, which can outlast the supervisor's answer (seen: the logger never heard pkmctl).
// Unless every reader had matched when the request was last written, wait (at most 2 s) until
// they have, and say it once more to those that came since: a repeat is answered again, never
// carried out twice. Requests are volatile: a reader matched after a write never gets it.
void on_record(const Target& t, pkm::runtime::NodeLoop& loop,
               pkm::runtime::Writer<pkm::msg::Request>& requests, const pkm::msg::Request& r,
               int matched_at_write) {
  if (!t.graph) return;
  const int readers =
      static_cast<int>(t.graph->nodes().size() + t.graph->nodes_of(pkm::config::LOGGER).size());
  if (matched_at_write >= readers) return;
  const auto until = std::chrono::steady_clock::now() + 2s;
  while (requests.core().matched() < readers && std::chrono::steady_clock::now() < until) {
    loop.wait(20ms);
    (void)loop.drain_events();
  }
  if (requests.core().matched() == matched_at_write) return;
  requests.write(r);
  (void)requests.core().wait_for_acks(200ms);  // delivered before this participant leaves
}

// Sends one request to the supervisor and waits for its reply.
int request(const Target& t, pkm::msg::RequestVerb verb, const std::string& argument,
            const char* what) {
  pkm::runtime::NodeLoop loop;
  pkm::runtime::Participant participant(t.participant());
  pkm::runtime::Writer<pkm::msg::Request> requests(participant, "request",
                                                   pkm::runtime::TopicKind::kRequest);
  pkm::runtime::Reader<pkm::msg::Reply> replies(participant, "reply",
                                                pkm::runtime::TopicKind::kReply);
  loop.watch(requests);
  loop.watch(replies);
  // Requests are volatile: wait until some node reads them (then re-send until answered).
  const auto give_up = std::chrono::steady_clock::now() + 3s;
  while (requests.core().matched() == 0 || replies.core().matched() == 0) {
    if (std::chrono::steady_clock::now() > give_up) {
      std::fprintf(stderr,
                   "pkmctl %s: no cell answers on domain %d with prefix '%s' (is it running?)\n",
                   what, t.domain, t.prefix.c_str());
      return 1;
    }
    loop.wait(20ms);
    (void)loop.drain_events();
  }
  pkm::msg::Request r;
  const auto now_us =
      static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch() / 1us);
  r.request_id((static_cast<std::uint64_t>(getpid()) << 32) | (now_us & 0xffffffffu));
  r.client("pkmctl-" + std::to_string(getpid()));
  r.target(t.supervisor);
  r.verb(verb);
  r.argument(argument);
  r.at_seq(t.at_cycle);
  const auto until = std::chrono::steady_clock::now() + 3s;
  auto resend = std::chrono::steady_clock::now();
  int matched_at_write = 0;  // readers the request had when it was last written
  pkm::msg::Reply y;
  while (std::chrono::steady_clock::now() < until) {
    // Until answered: a request written while the supervisor's reader is still matching is
    // lost (volatile topic); the supervisor answers a repeat without acting twice.
    if (std::chrono::steady_clock::now() >= resend) {
      matched_at_write = requests.core().matched();
      requests.write(r);
      resend += 250ms;
    }
    loop.wait(20ms);
    (void)loop.drain_events();
    while (replies.take(y)) {
      if (y.request_id() != r.request_id()) continue;
      on_record(t, loop, requests, r, matched_at_write);
      if (t.json)
        std::printf("{\"node\": \"%s\", \"ok\": %s, \"message\": \"%s\"}\n", y.node().c_str(),
                    y.ok() ? "true" : "false", y.message().c_str());
      else
        std::printf("%s: %s: %s\n", y.node().c_str(), y.ok() ? "done" : "refused",
                    y.message().c_str());
      return y.ok() ? 0 : 1;
    }
  }
  std::fprintf(stderr, "pkmctl %s: the supervisor '%s' did not answer within 3 s\n", what,
               t.supervisor.c_str());
  return 1;
}

// Every node's latest status. A cell answers once pkmctl's participant joined it — under DDS
// Security after a handshake with each node, one after another, which on a loaded host outlasted
// a fixed listening window: first the whole window (seen in CI: the supervisor's status missing),
// then a window of 1.5 s after the first node's report (seen in the suite: the supervisor's
// handshake came later). So: wait up to `--wait` until every node of the graph has reported; a
// node still absent then is named absent. Without a graph (how many nodes is not known): up to
// 1.5 s after the first report.
std::map<std::string, pkm::msg::NodeStatus> latest_statuses(const Target& t) {
  pkm::runtime::NodeLoop loop;
  pkm::runtime::Participant participant(t.participant());
  // Status is transient-local, keep-last 1 per node: a late reader gets every node's latest.
  pkm::runtime::Reader<pkm::msg::NodeStatus> statuses(participant, "status",
                                                      pkm::runtime::TopicKind::kStatus);
  loop.watch(statuses);
  const std::size_t expected = !t.node.empty() ? 1 : t.graph ? t.graph->nodes().size() : 0;
  std::map<std::string, pkm::msg::NodeStatus> latest;
  auto until = std::chrono::steady_clock::now() +
               std::chrono::milliseconds(static_cast<int>(t.wait_s * 1e3));
  bool first = true, complete = false;
  pkm::msg::NodeStatus s;
  while (std::chrono::steady_clock::now() < until) {
    loop.wait(50ms);
    (void)loop.drain_events();
    while (statuses.take(s))
      if (t.node.empty() || t.node == s.node().c_str()) latest[s.node().c_str()] = s;
    // Every node asked for has reported: 150 ms more, for the rest of what a late reader is sent
    // (transient-local: up to 32 of each node's statuses, oldest first) — else the first of it,
    // an old state, is what is shown (seen: a running supervisor shown "ready, cycle 0").
    if (!complete && expected > 0 && latest.size() >= expected) {
      complete = true;
      until = std::min(until, std::chrono::steady_clock::now() + 150ms);
    }
    if (expected == 0 && first && !latest.empty()) {
      first = false;
      until = std::min(until, std::chrono::steady_clock::now() + 1500ms);
    }
  }
  return latest;
}

void print_statuses(const Target& t, const std::map<std::string, pkm::msg::NodeStatus>& latest,
                    const std::vector<std::string>& absent) {
  if (t.json)
    std::printf("{\"nodes\": [");
  else
    std::printf("%-16s %-9s %10s %10s %9s %7s  %s\n", "node", "state", "cycle", "last seq",
                "deadline", "events", "detail");
  bool first = true;
  for (const auto& [name, x] : latest) {
    if (t.json)
      std::printf(
          "%s{\"node\": \"%s\", \"state\": \"%s\", \"cycle\": %llu, \"last_seq\": %llu, "
          "\"deadline_misses\": %llu, \"events\": %llu, \"detail\": \"%s\"}",
          first ? "" : ", ", name.c_str(), state_name(x.state()), (unsigned long long)x.cycle(),
          (unsigned long long)x.last_seq(), (unsigned long long)x.deadline_misses(),
          (unsigned long long)x.events(), x.detail().c_str());
    else
      std::printf("%-16s %-9s %10llu %10llu %9llu %7llu  %s\n", name.c_str(), state_name(x.state()),
                  (unsigned long long)x.cycle(), (unsigned long long)x.last_seq(),
                  (unsigned long long)x.deadline_misses(), (unsigned long long)x.events(),
                  x.detail().c_str());
    first = false;
  }
  if (t.json) {
    std::printf("], \"absent\": [");
    for (std::size_t i = 0; i < absent.size(); ++i)
      std::printf("%s\"%s\"", i ? ", " : "", absent[i].c_str());
    std::printf("]}\n");
  } else {
    for (const auto& name : absent) std::printf("%-16s %-9s\n", name.c_str(), "absent");
  }
}

}  // namespace

int status_command(const std::vector<std::string_view>& args) {
  const Target t = parse(args, Takes::kWait);
  const auto latest = latest_statuses(t);
  if (latest.empty()) {
    if (!t.node.empty())
      std::fprintf(stderr,
                   "pkmctl status: node '%s' does not report on domain %d with prefix '%s' within "
                   "%g s\n",
                   t.node.c_str(), t.domain, t.prefix.c_str(), t.wait_s);
    else
      std::fprintf(stderr,
                   "pkmctl status: no node reports on domain %d with prefix '%s' within %g s\n",
                   t.domain, t.prefix.c_str(), t.wait_s);
    return 1;
  }
  std::vector<std::string> absent;  // the graph's nodes that did not report
  if (!t.node.empty()) {
    if (!latest.count(t.node)) absent.push_back(t.node);
  } else if (t.graph) {
    for (const auto& n : t.graph->nodes())
      if (!latest.count(n.name)) absent.push_back(n.name);
  }
  print_statuses(t, latest, absent);
  return 0;
}

int stop_command(const std::vector<std::string_view>& args) {
  const Target t = parse(args, Takes::kCategory);
  return request(t, pkm::msg::VERB_STOP, std::to_string(t.category), "stop");
}

int reset_command(const std::vector<std::string_view>& args) {
  return request(parse(args), pkm::msg::VERB_RESET, "", "reset");
}

int swap_command(const std::vector<std::string_view>& args) {
  if (args.empty() || args[0].substr(0, 2) == "--")
    throw pkm::config::ConfigError(
        "swap needs the controller_id to make active, e.g. pkmctl swap arise --graph G");
  const std::string id(args[0]);
  return request(parse({args.begin() + 1, args.end()}, Takes::kAtCycle), pkm::msg::VERB_SWAP, id,
                 "swap");
}

}  // namespace pkmctl
