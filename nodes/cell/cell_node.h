#pragma once
// The one way to start a node of the cell. Every process is
//   <node> --graph GRAPH --node NAME [--domain D] [--prefix P] [--record PATH]
// and builds a cell::Node first: it blocks the shutdown signals, loads and validates the graph
// (and its scenario), checks that NAME is a node of the right kind, makes the node's logger and
// DDS participant, and offers what every node shares — its status, its events, the operator's
// requests and the runtime's status changes (deadline missed, liveliness) as logged events.
// The processes are thin shells around sim::PlantSide / ControllerSide and supervisor/.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <type_traits>
#include <vector>

#include <pkm/msg/pkm_msgs.h>

#include <spdlog/spdlog.h>

#include "event_queue.h"
#include "pkm/config/text_proto.h"
#include "pkm/robots/catalogue.h"
#include "pkm/runtime/node_loop.h"
#include "pkm/scenarios/graph.h"

namespace pkm::cell {

/// Command-line options common to every node; --domain/--prefix override the graph's (tests run
/// the same graph on private domains), --record overrides where a node records.
struct NodeOptions {
  std::string graph;
  std::string node;
  std::optional<int> domain;
  std::optional<std::string> prefix;
  std::string record;     ///< plant: CSV of every applied effort; logger: the MCAP file
  int state_readers = 0;  ///< plant: readers of the state to wait for (0: from the graph)
};

/// Parses the options; --help prints `usage` and exits 0, a bad option exits 2 naming it.
NodeOptions parse_options(int argc, char** argv, const char* program, const char* usage);

/// How a process starts one of its nodes: the node's options and the graph (loaded once per
/// process). `composed`: the node is one component of a process hosting several (nodes/host):
/// the host handles the shutdown signals, and the node's scheduling applies to its own thread.
struct NodeLaunch {
  NodeOptions options;
  std::shared_ptr<const scenarios::Graph> graph;
  bool composed = false;
};

/// Nanoseconds on the monotonic clock (the hop timestamps).
std::int64_t now_ns();

/// What poll() hands the operator's requests to: a callable, by reference. poll() runs every
/// cycle, and a std::function made there from a lambda allocated once the lambda's captures
/// outgrew the function's small buffer (the supervisor's did, every cycle).
class RequestHandler {
 public:
  RequestHandler() = default;  ///< none: requests to the node are refused
  template <class F, class = std::enable_if_t<!std::is_same_v<std::decay_t<F>, RequestHandler>>>
  RequestHandler(const F& handler) noexcept  // NOLINT: implicit, as a std::function's
      : handler_(&handler),
        call_([](const void* h, const msg::Request& r) { (*static_cast<const F*>(h))(r); }) {}
  explicit operator bool() const noexcept { return call_ != nullptr; }
  void operator()(const msg::Request& request) const { call_(handler_, request); }

 private:
  const void* handler_ = nullptr;
  void (*call_)(const void*, const msg::Request&) = nullptr;
};

class Node {
 public:
  /// Starts a node of kind `kind` from its program's command line; exits 2 with a clear
  /// message on a bad option, graph file (file:line:column) or node name.
  Node(int argc, char** argv, pkm::config::NodeKind kind, const char* extra_usage = "");
  /// Starts node `launch.options.node` (of kind `kind`) in a process that already loaded the
  /// graph; exits 2 with a clear message when the node is not one of kind `kind`.
  Node(const NodeLaunch& launch, pkm::config::NodeKind kind);
  ~Node();

  const NodeOptions& options() const { return options_; }
  const scenarios::Graph& graph() const { return *graph_; }
  const scenarios::GraphNode& spec() const { return spec_; }
  const scenarios::Scenario& scenario() const { return graph_->scenario(); }
  const std::string& name() const { return spec_.name; }
  spdlog::logger& log() { return *log_; }
  runtime::NodeLoop& loop() { return loop_; }
  runtime::Participant& participant() { return *participant_; }

  double dt() const { return dt_; }
  int samples() const { return samples_; }  ///< duration × rate + 1, or kOpenEndedSamples
  bool open_ended() const { return scenario().open_ended(); }
  bool realtime() const { return graph_->realtime(); }
  /// One of several components of its process (nodes/host): its cycle must not run in another
  /// component's thread (a law stuck in its compute would stall the plant's).
  bool composed() const { return composed_; }
  const std::string& prefix() const { return prefix_; }
  std::uint64_t robot_id() const { return robot_id_; }

  /// Publishes the node's status now (state changes are published at once; the rest every
  /// status period, default 200 ms, from poll()).
  /// RT but for the status write (fixed-size: `detail`'s first 255 characters; empty: kept).
  void set_state(msg::NodeState state, std::string_view detail = {});
  void set_status_period(std::chrono::milliseconds period) {
    status_period_ns_ = period.count() * 1'000'000;
  }
  /// Also publishes the status from poll() as soon as the last seq handled moved `seqs` past the
  /// last one published (0: by the period only). A node whose progress paces another's (the
  /// plant's paces the trajectory's stream) reports it per cycles as well as per time: in
  /// lockstep thousands of cycles pass in one status period.
  void set_status_every(long long seqs) { status_every_seqs_ = seqs; }
  msg::NodeState state() const { return status_.state(); }
  /// Records the cycle and the last state seq handled (for status and log lines).
  void set_cycle(std::uint64_t cycle, long long last_seq) {
    cycle_ = cycle;
    last_seq_ = last_seq;
  }
  std::uint64_t cycle() const { return cycle_; }
  /// Counts a cycle whose deadline this node missed (also reported in its status).
  void count_deadline_miss() { ++deadline_misses_; }
  std::uint64_t deadline_misses() const { return deadline_misses_; }

  /// RT. Raises an event: the node, its cycle, the seq concerned, why (`text`, its first 127
  /// characters), the stop it leads to, the actuator and the offending value and limit. Stamped
  /// now and queued (EventQueue); the node's reporter thread publishes and logs it (at the latest
  /// when the node ends). Allocates nothing, takes no lock.
  void raise(msg::EventReason reason, msg::StopCategory stop, std::string_view text,
             std::uint64_t seq = 0, int actuator = -1, double value = std::nan(""),
             double limit = std::nan("")) noexcept;
  std::uint64_t events_raised() const { return events_.load(std::memory_order_relaxed); }

  /// Handles what every loop iteration must: the runtime's status changes (logged; a missed
  /// DEADLINE or lost liveliness on a watched reader is counted and returned), the periodic
  /// status, and the operator's requests addressed to this node, handed to `on_request`
  /// (which answers with reply()). VERB_STATUS is answered here.
  struct Health {
    int deadline_missed = 0;  ///< DEADLINE misses reported by the runtime since last poll
    int liveliness_lost = 0;  ///< writers that stopped being alive since last poll
    int unmatched = 0;        ///< remote endpoints gone since last poll
  };
  /// `watched_topic` (a topic name without the prefix, e.g. "effort"): the counts are about
  /// that topic only; empty: about every endpoint.
  Health poll(RequestHandler on_request = {}, std::string_view watched_topic = {});
  void reply(const msg::Request& request, bool ok, const std::string& message);

 private:
  void publish_status();
  /// The reporter thread: publishes and logs the queued events until the node ends.
  void report_events();
  void publish_event(const msg::Event& event);
  void apply_scheduling(pkm::config::NodeKind kind);
  void start(pkm::config::NodeKind kind);
  runtime::NodeLoop loop_;  // first: blocks the shutdown signals before any thread exists
  NodeOptions options_;
  std::shared_ptr<const scenarios::Graph> graph_;
  bool composed_ = false;
  scenarios::GraphNode spec_;
  std::shared_ptr<spdlog::logger> log_;
  std::unique_ptr<runtime::Participant> participant_;
  std::unique_ptr<runtime::Writer<msg::NodeStatus>> status_writer_;
  std::unique_ptr<runtime::Writer<msg::Event>> event_writer_;
  std::unique_ptr<runtime::Reader<msg::Request>> requests_;
  std::unique_ptr<runtime::Writer<msg::Reply>> replies_;
  std::string watched_topic_, watched_;  // poll()'s watched topic, and its full name
  EventQueue event_queue_{1024};         // raise() → the reporter thread (publishes, logs)
  std::atomic<bool> reporter_stop_{false};
  std::thread reporter_;
  msg::NodeStatus status_;
  std::string prefix_;
  double dt_ = 0;
  int samples_ = 0;
  std::uint64_t robot_id_ = 0;
  std::uint64_t cycle_ = 0, deadline_misses_ = 0;
  std::atomic<std::uint64_t> events_{0};
  long long last_seq_ = -1;
  std::int64_t last_status_ns_ = 0, status_period_ns_ = 200'000'000;
  long long status_every_seqs_ = 0, last_status_seq_ = -1;
  std::map<std::string, msg::Reply> replied_;  // last reply per client (repeats)
};

}  // namespace pkm::cell
