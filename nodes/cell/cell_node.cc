#include "cell_node.h"

#include "pkm/deploy/bundle.h"
#include "pkm/deploy/dds_config.h"
#include "pkm/layout.h"
#include "pkm/runtime/cell_topics.h"
#include "pkm/runtime/realtime.h"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include <spdlog/sinks/stdout_color_sinks.h>

namespace pkm::cell {

NodeOptions parse_options(int argc, char** argv, const char* program, const char* usage) {
  NodeOptions o;
  auto usage_line = [&] {
    return std::string("usage: ") + program +
           " --graph GRAPH --node NAME [--domain D] [--prefix P] " + usage;
  };
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf("%s\n", usage_line().c_str());
      std::exit(0);
    }
    if (a == "--version") {
      std::printf("%s %s\n", program, layout::version());
      std::exit(0);
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "%s: option %s needs a value (see --help)\n", program, a.c_str());
      std::exit(2);
    }
    const std::string v = argv[++i];
    auto integer = [&]() {
      char* end = nullptr;
      const long x = std::strtol(v.c_str(), &end, 10);
      if (v.empty() || *end) {
        std::fprintf(stderr, "%s: %s expects an integer, not '%s'\n", program, a.c_str(),
                     v.c_str());
        std::exit(2);
      }
      return static_cast<int>(x);
    };
    if (a == "--graph")
      o.graph = v;
    else if (a == "--node")
      o.node = v;
    else if (a == "--domain")
      o.domain = integer();
    else if (a == "--prefix")
      o.prefix = v;
    else if (a == "--record")
      o.record = v;
    else if (a == "--state-readers")
      o.state_readers = integer();
    else {
      std::fprintf(stderr, "%s: unknown option %s (%s)\n", program, a.c_str(),
                   usage_line().c_str());
      std::exit(2);
    }
  }
  if (o.graph.empty()) {
    std::fprintf(stderr, "%s: --graph GRAPH is required (%s)\n", program, usage_line().c_str());
    std::exit(2);
  }
  return o;
}

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Before the DDS participant exists, so that its threads (receive, events) inherit it: the
// realtime priority of the node's kind and the graph's CPU for it. Needs CAP_SYS_NICE (or an
// rtprio limit) for the priority; without it the node says so and runs as it is.
void Node::apply_scheduling(pkm::config::NodeKind kind) {
  runtime::RealtimeOptions o;
  // Realtime mode: the loop's processes run SCHED_FIFO — on a shared 2-core host the loop otherwise
  // waits behind whatever else runs (measured: 40-cycle streaks of missed commands at 500 Hz).
  // The priorities by role are the deployment's (the systemd units carry the same).
  o.priority = realtime() ? deploy::realtime_priority(kind) : 0;
  o.cpu = spec_.cpu;
  o.this_thread_only = composed_;  // a component: its thread (and the DDS threads it makes)
  const int cpus = static_cast<int>(std::thread::hardware_concurrency());
  if (o.cpu >= cpus) {
    log_->warn("cycle 0: the graph pins this node to CPU {}, this host has {}: not pinned", o.cpu,
               cpus);
    o.cpu = -1;
  }
  if (o.priority == 0 && o.cpu < 0) return;
  if (const std::string error = runtime::apply_realtime_scheduling(o); !error.empty())
    log_->warn("cycle 0: scheduling not applied (priority {}, CPU {}): {}", o.priority, o.cpu,
               error);
  else
    log_->info("cycle 0: {}, CPU {}",
               o.priority > 0 ? "SCHED_FIFO priority " + std::to_string(o.priority)
                              : std::string("default scheduler"),
               o.cpu >= 0 ? std::to_string(o.cpu) : std::string("any"));
}

Node::Node(int argc, char** argv, pkm::config::NodeKind kind, const char* extra_usage) {
  loop_.handle_shutdown_signals();
  const char* program = scenarios::program_name(kind);
  options_ = parse_options(argc, argv, program, extra_usage);
  try {
    graph_ = std::make_shared<const scenarios::Graph>(scenarios::Graph::load(options_.graph));
    if (options_.node.empty()) {  // the one node of this kind, if there is only one
      const auto of_kind = graph_->nodes_of(kind);
      if (of_kind.size() != 1)
        throw config::ConfigError(
            options_.graph + ": the graph has " + std::to_string(of_kind.size()) + " " +
            std::string(scenarios::to_string(kind)) + " nodes: say which with --node NAME");
      options_.node = of_kind.front().name;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", program, e.what());
    std::exit(2);
  }
  start(kind);
}

Node::Node(const NodeLaunch& launch, pkm::config::NodeKind kind)
    : options_(launch.options), graph_(launch.graph), composed_(launch.composed) {
  start(kind);
}

// What both constructors share once the graph is loaded: the node's spec, logger, scheduling,
// participant and the topics every node has.
void Node::start(pkm::config::NodeKind kind) {
  const char* program = scenarios::program_name(kind);
  try {
    spec_ = graph_->node(options_.node);
    if (spec_.kind != kind)
      throw config::ConfigError(options_.graph + ": node '" + spec_.name + "' is a " +
                                std::string(scenarios::to_string(spec_.kind)) + ", not a " +
                                std::string(scenarios::to_string(kind)));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", program, e.what());
    std::exit(2);
  }
  log_ = spdlog::stderr_color_mt(spec_.name);
  log_->set_pattern("[%H:%M:%S.%e] [%n] [%l] %v");
  prefix_ = options_.prefix.value_or(graph_->prefix());
  dt_ = 1.0 / scenario().rate_hz();
  samples_ = static_cast<int>(scenario().samples());
  robot_id_ = runtime::robot_id(scenario().robot_name(), prefix_);
  apply_scheduling(kind);
  // In lockstep the graph runs as fast as it can, with no clock: only a stall of a second is a
  // missed deadline there.
  const double period = realtime() ? dt_ : 1.0;
  // Its host's DDS configuration (loopback without hosts; deploy/) and its own backend.
  const auto dds = deploy::dds_config(*graph_, spec_);
  try {  // a participant that cannot be made (its DDS Security files, its profile): a clear end
    participant_ = std::make_unique<runtime::Participant>(runtime::ParticipantConfig{
        spec_.name, dds.profile_file, dds.profile_name, options_.domain.value_or(graph_->domain()),
        prefix_, period, runtime::parse_backend(dds.backend), dds.profile_xml, dds.statistics,
        deploy::participant_user_data(graph_->name(), spec_.name,
                                      std::string(scenarios::to_string(spec_.kind)), spec_.host),
        dds.security_dir.empty() ? runtime::SecurityFiles{}
                                 : runtime::SecurityFiles::in(dds.security_dir, spec_.name)});
  } catch (const std::exception& e) {
    log_->critical("cycle 0: {}", e.what());
    std::exit(2);
  }
  status_writer_ = std::make_unique<runtime::Writer<msg::NodeStatus>>(*participant_, "status",
                                                                      runtime::TopicKind::kStatus);
  event_writer_ = std::make_unique<runtime::Writer<msg::Event>>(*participant_, "events",
                                                                runtime::TopicKind::kEvent);
  requests_ = std::make_unique<runtime::Reader<msg::Request>>(*participant_, "request",
                                                              runtime::TopicKind::kRequest);
  replies_ = std::make_unique<runtime::Writer<msg::Reply>>(*participant_, "reply",
                                                           runtime::TopicKind::kReply);
  loop_.watch(*requests_);
  status_.node(spec_.name);
  status_.schema_version(msg::MSG_SCHEMA_VERSION);
  set_state(msg::NODE_STARTING, std::string(program));
  reporter_ = std::thread([this] { report_events(); });
}

Node::~Node() {
  if (reporter_.joinable()) {  // every event raised is published before the node ends
    reporter_stop_.store(true);
    event_queue_.wake();
    reporter_.join();
  }
  if (participant_) {
    // The final status (cycles, deadline misses, events) outlives the process: transient-local.
    publish_status();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

void Node::publish_status() {
  status_.stamp_ns(now_ns());
  status_.cycle(cycle_);
  status_.last_seq(last_seq_ < 0 ? 0 : static_cast<std::uint64_t>(last_seq_));
  status_.deadline_misses(deadline_misses_);
  status_.events(events_);
  status_writer_->write(status_);
  last_status_ns_ = status_.stamp_ns();
  last_status_seq_ = last_seq_;
}

void Node::set_state(msg::NodeState state, std::string_view detail) {
  status_.state(state);
  if (!detail.empty()) {
    char text[256];
    std::snprintf(text, sizeof text, "%.*s", static_cast<int>(detail.size()), detail.data());
    status_.detail(text);
  }
  publish_status();
}

void Node::raise(msg::EventReason reason, msg::StopCategory stop, std::string_view text,
                 std::uint64_t seq, int actuator, double value, double limit) noexcept {
  msg::Event e;  // fixed-size fields: built on the stack, copied into the queue
  e.node(spec_.name);
  e.stamp_ns(now_ns());
  e.cycle(cycle_);
  e.seq(seq);
  e.reason(reason);
  e.stop(stop);
  e.actuator(static_cast<std::int16_t>(actuator));
  e.value(value);
  e.limit(limit);
  char line[128];
  std::snprintf(line, sizeof line, "%.*s", static_cast<int>(text.size()), text.data());
  e.text(line);
  events_.fetch_add(1, std::memory_order_relaxed);
  (void)event_queue_.push(e);  // full: counted, and the reporter says so
}

void Node::publish_event(const msg::Event& e) {
  event_writer_->write(e);
  if (e.stop() == msg::STOP_NONE)
    log_->warn("cycle {}: event: {}", e.cycle(), e.text().c_str());
  else
    log_->error("cycle {}: event (stop category {}): {}", e.cycle(), static_cast<int>(e.stop()) - 1,
                e.text().c_str());
}

void Node::report_events() {
  // Behind the node's cycle, ahead of the rest of the host: in a realtime node (SCHED_FIFO,
  // inherited) the lowest FIFO priority — the loop's threads (60 and up) go first, and an event
  // is not kept waiting behind every ordinary process on a loaded host.
  int policy = SCHED_OTHER;
  sched_param param{};
  if (pthread_getschedparam(pthread_self(), &policy, &param) == 0 && policy != SCHED_OTHER) {
    param.sched_priority = sched_get_priority_min(SCHED_FIFO);
    (void)pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  }
  msg::Event e;
  std::uint32_t rung = 0;
  std::uint64_t told = 0;
  for (;;) {
    const bool last = reporter_stop_.load();
    while (event_queue_.pop(e)) publish_event(e);
    if (const auto dropped = event_queue_.dropped(); dropped > told) {
      log_->error("cycle {}: {} events not published: raised faster than published", cycle_,
                  dropped - told);
      told = dropped;
    }
    if (last) return;
    rung = event_queue_.wait(rung);
  }
}

Node::Health Node::poll(RequestHandler on_request, std::string_view watched_topic) {
  Health h;
  // The watched topic's full name, built once (poll runs every cycle: no allocation there).
  if (watched_topic != watched_topic_) {
    watched_topic_ = std::string(watched_topic);
    watched_ = watched_topic.empty() ? std::string() : participant_->topic_name(watched_topic);
  }
  const std::string& watched = watched_;
  for (const auto& e : loop_.drain_events()) {
    using K = runtime::EndpointEvent::Kind;
    const bool counted = watched.empty() || e.topic == watched;
    if (e.kind == K::kDeadlineMissed) {
      if (counted) h.deadline_missed += e.change;
      deadline_misses_ += static_cast<std::uint64_t>(std::max(e.change, 0));
      // Every miss would flood the log at 1 kHz: the first and then every 100th.
      if (deadline_misses_ == 1 || deadline_misses_ % 100 == 0)
        log_->warn("cycle {}: deadline missed on {} ({} so far)", cycle_, e.topic, e.total);
      continue;
    }
    if (counted && e.kind == K::kLivelinessChanged && e.change < 0) h.liveliness_lost -= e.change;
    if (counted && e.kind == K::kUnmatched) h.unmatched -= e.change;
    if (e.kind == K::kIncompatibleQos)
      log_->error("cycle {}: incompatible QoS on {} ({}): that endpoint is ignored", cycle_,
                  e.topic, e.detail);
    else
      log_->info("cycle {}: {} on {} ({}{})", cycle_, runtime::to_string(e.kind), e.topic, e.total,
                 e.detail.empty() ? "" : ", " + e.detail);
  }
  // Who DDS Security kept out (where the vendor reports it: Fast DDS), on record as events.
  for (const auto& refused : participant_->take_refused())
    raise(msg::REASON_SECURITY_REFUSED, msg::STOP_NONE,
          "participant " + refused.guid + " refused: " + refused.why, 0, -1, std::nan(""),
          std::nan(""));
  msg::Request r;
  while (requests_->take(r)) {
    const std::string target = r.target().c_str();
    if (target != "*" && target != spec_.name) continue;
    // Clients re-send a request until it is answered (requests are volatile: one written as we
    // match is lost): a repeat is answered again, never carried out twice.
    if (auto it = replied_.find(r.client().c_str());
        it != replied_.end() && it->second.request_id() == r.request_id()) {
      replies_->write(it->second);
      continue;
    }
    if (r.verb() == msg::VERB_STATUS) {
      publish_status();
      reply(r, true, status_.detail().c_str());
    } else if (on_request) {
      on_request(r);
    } else if (target == spec_.name) {
      reply(r, false, "this node takes no such request");
    }
  }
  if (now_ns() - last_status_ns_ > status_period_ns_ ||
      (status_every_seqs_ > 0 && last_seq_ - last_status_seq_ >= status_every_seqs_))
    publish_status();
  return h;
}

void Node::reply(const msg::Request& request, bool ok, const std::string& message) {
  msg::Reply y;
  y.request_id(request.request_id());
  y.client(request.client());
  y.node(spec_.name);
  y.stamp_ns(now_ns());
  y.ok(ok);
  y.message(message.substr(0, 255));
  replies_->write(y);
  replied_[request.client().c_str()] = y;
  log_->info("cycle {}: request {} from {}: {} ({})", cycle_, static_cast<int>(request.verb()),
             request.client().c_str(), ok ? "done" : "refused", message);
}

}  // namespace pkm::cell
