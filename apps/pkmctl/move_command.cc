// pkmctl move: an application's motion for an open-ended cell (a scenario without a trajectory),
// sent on the `goal` topic to its trajectory node, which checks the whole path on the robot's
// model and answers on `goal_status` (nodes/cell/goal_desk.h). Waits for the goal's end.
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <pkm/msg/pkm_msgs.h>
#include <nlohmann/json.hpp>

#include "cell_target.h"
#include "commands.h"
#include "pkm/client/motion_client.h"
#include "pkm/client/waypoint_file.h"
#include "pkm/config/text_proto.h"

namespace pkmctl {
namespace {

using namespace std::chrono_literals;
using pkm::config::ConfigError;

struct Move {
  CellTarget target;
  pkm::msg::MotionGoal goal;
  bool json = false, wait = true;
  double wait_s = 120;
};

double number(const std::string& option, const std::string& v) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !std::isfinite(x))
    throw ConfigError(option + ": expected a number, not '" + v + "'");
  return x;
}

// The goal of the coordinates given on the command line: X Y Z [ALPHA] (offsets from home, m and
// rad), or with --joints one position per actuator.
pkm::msg::MotionGoal goal_of(const std::vector<double>& values, bool joints,
                             const pkm::client::Timing& timing) {
  using pkm::client::MotionClient;
  if (joints) {
    if (values.empty() || values.size() > pkm::msg::MAX_ACTUATORS)
      throw ConfigError("--joints: expected one position per actuator (rad or m)");
    return MotionClient::move_joints(std::vector<std::vector<double>>{values}, timing);
  }
  if (values.size() < 3 || values.size() > 4)
    throw ConfigError(
        "expected X Y Z [ALPHA] (offsets from home, m and rad), --file, --joints Q1 … or --cancel");
  return MotionClient::move_to(
      pkm::Xyza(values[0], values[1], values[2], values.size() == 4 ? values[3] : 0.0), timing);
}

Move parse_move(std::vector<std::string_view> args) {
  Move m;
  m.target = parse_cell_target(args);
  if (!m.target.graph) throw ConfigError("pkmctl move needs --graph (the cell's robot and nodes)");
  pkm::client::Timing timing;
  std::vector<double> values;
  std::string file;
  bool joints = false;
  pkm::msg::GoalKind kind = pkm::msg::GOAL_QUEUE;
  std::uint64_t at_cycle = 0;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string a(args[i]);
    auto value = [&] {
      if (i + 1 >= args.size()) throw ConfigError("option " + a + " needs a value");
      return std::string(args[++i]);
    };
    if (a == "--json")
      m.json = true;
    else if (a == "--no-wait")
      m.wait = false;
    else if (a == "--wait")
      m.wait_s = number(a, value());
    else if (a == "--duration")
      timing.duration_s = number(a, value());
    else if (a == "--velocity")
      timing.max_velocity = number(a, value());
    else if (a == "--acceleration")
      timing.max_acceleration = number(a, value());
    else if (a == "--jerk")
      timing.max_jerk = number(a, value());
    else if (a == "--file")
      file = value();
    else if (a == "--joints")
      joints = true;
    else if (a == "--replace")
      kind = pkm::msg::GOAL_REPLACE;
    else if (a == "--cancel")
      kind = pkm::msg::GOAL_CANCEL;
    else if (a == "--at-cycle")
      at_cycle = static_cast<std::uint64_t>(number(a, value()));
    else if (!a.empty() && (a[0] != '-' || (a.size() > 1 && (std::isdigit(a[1]) || a[1] == '.'))))
      values.push_back(number("coordinate", a));
    else
      throw ConfigError("unexpected argument '" + a + "' (see pkmctl move --help)");
  }
  if (kind == pkm::msg::GOAL_CANCEL) {
    m.goal = pkm::client::MotionClient::cancel(timing.max_acceleration, timing.max_jerk);
  } else {
    m.goal = file.empty() ? goal_of(values, joints, timing)
                          : pkm::client::read_waypoint_file(file, timing);
    m.goal.kind(kind);
    m.goal.replace_at_seq(at_cycle);
  }
  return m;
}

void print(const Move& m, const pkm::msg::GoalStatus& s) {
  const char* state = pkm::client::to_string(s.state());
  if (m.json) {
    const nlohmann::ordered_json j = {
        {"goal_id", s.goal_id()},       {"client", s.client().c_str()}, {"state", state},
        {"start_cycle", s.start_seq()}, {"end_cycle", s.end_seq()},     {"fraction", s.fraction()},
        {"reason", s.reason().c_str()}};
    std::printf("%s\n", j.dump().c_str());
  } else if (s.state() == pkm::msg::GOAL_REFUSED) {
    std::printf("goal %llu: refused: %s\n", (unsigned long long)s.goal_id(), s.reason().c_str());
  } else {
    std::printf("goal %llu: %s (cycles %llu to %llu, %.0f %%)\n", (unsigned long long)s.goal_id(),
                state, (unsigned long long)s.start_seq(), (unsigned long long)s.end_seq(),
                100.0 * s.fraction());
  }
  std::fflush(stdout);
}

}  // namespace

int move_command(const std::vector<std::string_view>& args) {
  Move m = parse_move(args);
  const auto& g = *m.target.graph;
  pkm::client::MotionClient cell(m.target.participant("pkmctl"), g.scenario().robot_name());
  // The goal topic is volatile: written once every reader of the graph (its trajectory nodes and
  // loggers) has matched, it reaches each — and is taken once.
  const int readers = static_cast<int>(g.nodes_of(pkm::config::TRAJECTORY).size() +
                                       g.nodes_of(pkm::config::LOGGER).size());
  if (!cell.connect(10s, readers)) {
    std::fprintf(stderr,
                 "pkmctl move: no open-ended cell takes goals on domain %d with prefix '%s' (is "
                 "one running?)\n",
                 m.target.domain, m.target.prefix.c_str());
    return 1;
  }
  const auto id = cell.send(m.goal);
  std::optional<pkm::msg::GoalStatus> last;
  const auto timeout = std::chrono::milliseconds(static_cast<long long>(m.wait_s * 1e3));
  if (m.wait) {
    last = cell.wait(id, timeout, [&](const pkm::msg::GoalStatus& s) { print(m, s); });
  } else if ((last = cell.next_status(timeout))) {
    print(m, *last);
  }
  if (!last) {
    std::fprintf(stderr, "pkmctl move: goal %llu: no %s within %g s\n", (unsigned long long)id,
                 m.wait ? "end" : "answer", m.wait_s);
    return 1;
  }
  if (last->state() == pkm::msg::GOAL_ABORTED)
    std::fprintf(stderr, "pkmctl move: goal %llu aborted: %s\n", (unsigned long long)id,
                 last->reason().c_str());
  // Exit 0 only when the goal did what was asked (and, --no-wait, when it was taken).
  const auto s = last->state();
  return s == pkm::msg::GOAL_SUCCEEDED || (!m.wait && s != pkm::msg::GOAL_REFUSED) ? 0 : 1;
}

}  // namespace pkmctl
