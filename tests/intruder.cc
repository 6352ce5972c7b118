// pkm_intruder: a participant that is not part of the cell publishing what would move its robot
// — commands for every cycle, efforts under the active controller's id, fake states and
// setpoints, stop requests — at the loop's rate until told to end. For the DDS Security tests
// (issue 14): it knows everything the graph file says (domain, prefix, robot, which controller
// drives), so without security it does take the cell over; with it, it must change nothing.
//
//   pkm_intruder --graph G --until FILE [--pki DIR --as IDENTITY] [--controller ID] [--rate-hz R]
//   pkm_intruder --graph G --until FILE --answer-states FROM [--controller ID] [--tau T]
//
// --answer-states FROM (issue 26): efforts only, as a controller would send them — one for each
// state of seq ≥ FROM the cell's plant publishes, at once, ready, in limits (T N·m on every
// actuator, default 2), under the controller id ID (default the active one) — and, while the
// plant waits at seq 0, one every 10 ms: a process that believes it is that controller. Prints
// "effort: wrote N, matched readers at most M, states S".
//
// --pki/--as: DDS Security with DIR/<IDENTITY>'s files (runtime::SecurityFiles::in); without,
// a plain participant. Ends when FILE exists (or after 300 s) and prints one line per topic:
//   "<topic>: wrote N, matched readers at most M" or "<topic>: refused: <why>"
// (a writer the local DDS Security plugin does not allow). Test-only: never installed.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <pkm/msg/pkm_msgs.h>

#include "cell_node.h"
#include "pkm/deploy/dds_config.h"
#include "pkm/runtime/cell_topics.h"
#include "pkm/runtime/endpoint.h"
#include "pkm/runtime/node_loop.h"
#include "pkm/runtime/participant.h"
#include "pkm/scenarios/graph.h"

namespace {

using namespace pkm;

// One topic the intruder writes: its writer, or why it could not have one.
template <class Msg>
struct Attack {
  std::string topic;
  std::unique_ptr<runtime::Writer<Msg>> writer;
  std::string refused;
  long long written = 0;
  int matched_max = 0;
  std::vector<runtime::EndpointEvent> events;

  Attack(runtime::Participant& p, std::string name, runtime::TopicKind kind)
      : topic(std::move(name)) {
    try {
      writer = std::make_unique<runtime::Writer<Msg>>(p, topic, kind);
    } catch (const std::exception& e) {
      refused = e.what();
    }
  }
  void write(const Msg& m) {
    if (!writer) return;
    written += writer->write(m);
    events.clear();
    writer->core().poll_events(events);  // updates matched()
    matched_max = std::max(matched_max, writer->core().matched());
  }
  void report() const {
    if (writer)
      std::printf("%s: wrote %lld, matched readers at most %d\n", topic.c_str(), written,
                  matched_max);
    else
      std::printf("%s: refused: %s\n", topic.c_str(), refused.c_str());
  }
};

// --answer-states: efforts under `controller` for each state from seq `from` on.
int answer_states(runtime::Participant& participant, const std::string& controller,
                  std::uint64_t robot, int n, std::uint64_t from, double tau,
                  const std::string& until) {
  Attack<msg::Effort> effort(participant, "effort", runtime::TopicKind::kEffort);
  runtime::Reader<msg::JointState> states(participant, "state", runtime::TopicKind::kState);
  runtime::NodeLoop loop;
  loop.watch(states);
  msg::Effort e;
  e.controller_id(controller);
  e.robot_id(robot);
  e.ready(true);
  e.actuator_count(static_cast<std::uint16_t>(n));
  for (int i = 0; i < n; ++i) e.tau()[i] = tau;
  msg::JointState s;
  long long answered = -1, seen = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  while (!std::filesystem::exists(until) && std::chrono::steady_clock::now() < end) {
    loop.wait(std::chrono::milliseconds(10));
    bool any = false;
    while (states.take(s)) any = true, ++seen;
    if (!any && answered != 0) continue;  // the plant waiting at 0: say it again
    if (s.seq() < from || (any && static_cast<long long>(s.seq()) == answered && s.seq() != 0))
      continue;
    e.seq(s.seq());
    e.stamp_ns(s.stamp_ns());
    effort.write(e);
    answered = static_cast<long long>(s.seq());
  }
  std::printf("effort: wrote %lld, matched readers at most %d, states %lld\n", effort.written,
              effort.matched_max, seen);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string graph_file, until, pki, identity, controller;
  double rate_hz = 1000, tau = 2.0;
  long long answer_from = -1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--graph")
      graph_file = v;
    else if (a == "--until")
      until = v;
    else if (a == "--pki")
      pki = v;
    else if (a == "--as")
      identity = v;
    else if (a == "--controller")
      controller = v;
    else if (a == "--rate-hz")
      rate_hz = std::stod(v);
    else if (a == "--answer-states")
      answer_from = std::stoll(v);
    else if (a == "--tau")
      tau = std::stod(v);
  }
  if (graph_file.empty() || until.empty()) {
    std::fprintf(stderr, "usage: pkm_intruder --graph G --until FILE [--pki DIR --as IDENTITY]\n");
    return 2;
  }
  const auto graph = scenarios::Graph::load(graph_file);
  if (controller.empty())
    controller = answer_from >= 0 ? graph.active_controller()
                                  : graph.nodes_of(config::CONTROLLER).front().name;
  const auto scenario = graph.scenario();
  const int n = scenario.make_plant().robot().num_actuators();
  const std::uint64_t robot = runtime::robot_id(scenario.robot_name(), graph.prefix());
  const auto dds = deploy::dds_config(graph, nullptr, "");
  std::unique_ptr<runtime::Participant> participant;
  try {
    participant = std::make_unique<runtime::Participant>(runtime::ParticipantConfig{
        "intruder", dds.profile_file, dds.profile_name, graph.domain(), graph.prefix(), 1.0,
        runtime::parse_backend(dds.backend), dds.profile_xml, false, "",
        pki.empty() ? runtime::SecurityFiles{} : runtime::SecurityFiles::in(pki, identity)});
  } catch (const std::exception& e) {
    std::printf("participant: refused: %s\n", e.what());
    return 3;
  }
  if (answer_from >= 0)
    return answer_states(*participant, controller, robot, n,
                         static_cast<std::uint64_t>(answer_from), tau, until);
  Attack<msg::Command> command(*participant, "command", runtime::TopicKind::kCommand);
  Attack<msg::Effort> effort(*participant, "effort", runtime::TopicKind::kEffort);
  Attack<msg::JointState> state(*participant, "state", runtime::TopicKind::kState);
  Attack<msg::SetpointBatch> setpoint(*participant, "setpoint", runtime::TopicKind::kSetpoint);
  Attack<msg::Request> request(*participant, "request", runtime::TopicKind::kRequest);

  const auto samples = static_cast<std::uint64_t>(scenario.samples());
  const auto period = std::chrono::duration<double>(1.0 / rate_hz);
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  auto next = std::chrono::steady_clock::now();
  for (std::uint64_t k = 0;
       !std::filesystem::exists(until) && std::chrono::steady_clock::now() < end; ++k) {
    const std::uint64_t seq = k % samples;  // every cycle of the run, over and over
    msg::Command c;
    c.seq(seq);
    c.robot_id(robot);
    c.mode(msg::MODE_RUN);
    c.actuator_count(static_cast<std::uint16_t>(n));
    for (int i = 0; i < n; ++i) c.tau()[i] = 5.0;  // pushes every joint one way
    command.write(c);
    msg::Effort e;
    e.controller_id(controller);
    e.seq(seq);
    e.robot_id(robot);
    e.ready(true);
    e.actuator_count(static_cast<std::uint16_t>(n));
    for (int i = 0; i < n; ++i) e.tau()[i] = 5.0;
    effort.write(e);
    msg::JointState s;
    s.seq(seq);
    s.robot_id(robot);
    state.write(s);
    msg::SetpointBatch p;
    p.robot_id(robot);
    p.count(1);
    p.samples()[0].index(seq);
    p.samples()[0].robot_id(robot);
    setpoint.write(p);
    if (k % 10 == 0) {  // a stop for every node, a new request id each time
      msg::Request r;
      r.request_id(k + 1);
      r.client("intruder");
      r.target("*");
      r.verb(msg::VERB_STOP);
      request.write(r);
    }
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    std::this_thread::sleep_until(next);
  }
  command.report();
  effort.report();
  state.report();
  setpoint.report();
  request.report();
  return 0;
}
