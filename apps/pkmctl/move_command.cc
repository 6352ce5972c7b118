// pkmctl move: an application's motion for an open-ended cell (a scenario without a trajectory),
// sent on the `goal` topic to its trajectory node, which checks the whole path on the robot's
// model and answers on `goal_status` (nodes/cell/goal_desk.h). Waits for the goal's end.
#include <unistd.h>

#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <pkm/msg/pkm_msgs.h>
#include <nlohmann/json.hpp>

#include "cell_node.h"
#include "cell_target.h"
#include "commands.h"
#include "pkm/config/text_proto.h"
#include "pkm/runtime/node_loop.h"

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

// One way-point from "x y z [alpha]" (offsets from home, m and rad) and the timing options.
pkm::msg::GoalPoint point(const std::vector<double>& xyza, const pkm::msg::GoalPoint& timing) {
  pkm::msg::GoalPoint p = timing;
  std::array<double, pkm::msg::MAX_POSE> offset{};
  for (std::size_t a = 0; a < xyza.size() && a < offset.size(); ++a) offset[a] = xyza[a];
  p.offset(offset);
  return p;
}

// WAYPOINTS: one way-point per line, "x,y,z[,alpha[,duration_s]]"; '#' starts a comment.
void read_waypoints(const std::string& path, const pkm::msg::GoalPoint& timing,
                    pkm::msg::MotionGoal& goal) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot read the way-point file");
  int line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::vector<double> v;
    std::stringstream cells(line);
    int column = 1;
    for (std::string cell; std::getline(cells, cell, ',');) {
      try {
        v.push_back(number("value", cell));
      } catch (const ConfigError&) {
        throw ConfigError(path + ":" + std::to_string(line_no) + ":" + std::to_string(column) +
                          ": expected a number, not '" + cell + "'");
      }
      column += static_cast<int>(cell.size()) + 1;
    }
    if (v.size() < 3 || v.size() > 5)
      throw ConfigError(path + ":" + std::to_string(line_no) +
                        ":1: expected x,y,z[,alpha[,duration_s]]");
    if (goal.count() >= pkm::msg::MAX_GOAL_POINTS)
      throw ConfigError(path + ":" + std::to_string(line_no) + ":1: more than " +
                        std::to_string(pkm::msg::MAX_GOAL_POINTS) + " way-points");
    auto p = point({v.begin(), v.begin() + std::min<std::size_t>(v.size(), 4)}, timing);
    if (v.size() == 5) p.duration_s(v[4]);
    goal.points()[goal.count()] = p;
    goal.count(goal.count() + 1);
  }
}

Move parse_move(std::vector<std::string_view> args) {
  Move m;
  m.target = parse_cell_target(args);
  if (!m.target.graph) throw ConfigError("pkmctl move needs --graph (the cell's robot and nodes)");
  pkm::msg::GoalPoint timing;
  std::vector<double> xyza;
  std::string file;
  m.goal.kind(pkm::msg::GOAL_QUEUE);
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
      timing.duration_s(number(a, value()));
    else if (a == "--velocity")
      timing.max_velocity(number(a, value()));
    else if (a == "--acceleration")
      timing.max_acceleration(number(a, value()));
    else if (a == "--jerk")
      timing.max_jerk(number(a, value()));
    else if (a == "--file")
      file = value();
    else if (a == "--replace")
      m.goal.kind(pkm::msg::GOAL_REPLACE);
    else if (a == "--cancel")
      m.goal.kind(pkm::msg::GOAL_CANCEL);
    else if (a == "--at-cycle")
      m.goal.replace_at_seq(static_cast<std::uint64_t>(number(a, value())));
    else if (!a.empty() && (a[0] != '-' || (a.size() > 1 && (std::isdigit(a[1]) || a[1] == '.'))))
      xyza.push_back(number("coordinate", a));
    else
      throw ConfigError("unexpected argument '" + a + "' (see pkmctl move --help)");
  }
  if (m.goal.kind() == pkm::msg::GOAL_CANCEL) {
    if (timing.max_acceleration() > 0 || timing.max_jerk() > 0) {
      m.goal.points()[0] = timing;
      m.goal.count(1);
    }
  } else if (!file.empty()) {
    read_waypoints(file, timing, m.goal);
  } else if (xyza.size() == 3 || xyza.size() == 4) {
    m.goal.points()[0] = point(xyza, timing);
    m.goal.count(1);
  } else {
    throw ConfigError("expected X Y Z [ALPHA] (offsets from home, m and rad), --file or --cancel");
  }
  const auto& g = *m.target.graph;
  m.goal.robot_id(pkm::cell::robot_id(g.scenario().robot_name(), m.target.prefix));
  m.goal.client("pkmctl-" + std::to_string(getpid()));
  m.goal.goal_id(static_cast<std::uint64_t>(std::chrono::system_clock::now().time_since_epoch() /
                                            std::chrono::microseconds(1)));
  return m;
}

const char* state_name(pkm::msg::GoalState s) {
  static const char* names[] = {"refused", "queued", "active", "succeeded", "replaced", "canceled"};
  const auto i = static_cast<unsigned>(s);
  return i < 6 ? names[i] : "unknown";
}

bool final_state(pkm::msg::GoalState s) {
  return s == pkm::msg::GOAL_REFUSED || s == pkm::msg::GOAL_SUCCEEDED ||
         s == pkm::msg::GOAL_REPLACED || s == pkm::msg::GOAL_CANCELED;
}

void print(const Move& m, const pkm::msg::GoalStatus& s) {
  if (m.json) {
    const nlohmann::ordered_json j = {
        {"goal_id", s.goal_id()},         {"client", s.client().c_str()},
        {"state", state_name(s.state())}, {"start_cycle", s.start_seq()},
        {"end_cycle", s.end_seq()},       {"fraction", s.fraction()},
        {"reason", s.reason().c_str()}};
    std::printf("%s\n", j.dump().c_str());
  } else if (s.state() == pkm::msg::GOAL_REFUSED) {
    std::printf("goal %llu: refused: %s\n", (unsigned long long)s.goal_id(), s.reason().c_str());
  } else {
    std::printf("goal %llu: %s (cycles %llu to %llu, %.0f %%)\n", (unsigned long long)s.goal_id(),
                state_name(s.state()), (unsigned long long)s.start_seq(),
                (unsigned long long)s.end_seq(), 100.0 * s.fraction());
  }
  std::fflush(stdout);
}

}  // namespace

int move_command(const std::vector<std::string_view>& args) {
  const Move m = parse_move(args);
  pkm::runtime::NodeLoop loop;
  pkm::runtime::Participant participant(m.target.participant());
  pkm::runtime::Writer<pkm::msg::MotionGoal> goals(participant, "goal",
                                                   pkm::runtime::TopicKind::kGoal);
  pkm::runtime::Reader<pkm::msg::GoalStatus> statuses(participant, "goal_status",
                                                      pkm::runtime::TopicKind::kGoalStatus);
  loop.watch(goals);
  loop.watch(statuses);
  // The goal topic is volatile: written once every reader of the graph (its trajectory nodes and
  // loggers) has matched, it reaches each — and is taken once.
  const auto& g = *m.target.graph;
  const int readers = static_cast<int>(g.nodes_of(pkm::config::TRAJECTORY).size() +
                                       g.nodes_of(pkm::config::LOGGER).size());
  const auto give_up = std::chrono::steady_clock::now() + 10s;
  while (goals.core().matched() < readers || statuses.core().matched() < 1) {
    if (std::chrono::steady_clock::now() > give_up) {
      std::fprintf(stderr,
                   "pkmctl move: no open-ended cell takes goals on domain %d with prefix "
                   "'%s' (is one running?)\n",
                   m.target.domain, m.target.prefix.c_str());
      return 1;
    }
    loop.wait(20ms);
    (void)loop.drain_events();
  }
  goals.write(m.goal);
  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::milliseconds(static_cast<long long>(m.wait_s * 1e3));
  for (pkm::msg::GoalStatus s; std::chrono::steady_clock::now() < until;) {
    loop.wait(20ms);
    (void)loop.drain_events();
    while (statuses.take(s)) {
      if (s.goal_id() != m.goal.goal_id() ||
          std::string_view(s.client().c_str()) != m.goal.client().c_str())
        continue;
      print(m, s);
      if (final_state(s.state()) || !m.wait)
        return s.state() == pkm::msg::GOAL_REFUSED || s.state() == pkm::msg::GOAL_REPLACED ||
               s.state() == pkm::msg::GOAL_CANCELED;
    }
  }
  std::fprintf(stderr, "pkmctl move: goal %llu: no end within %g s\n",
               (unsigned long long)m.goal.goal_id(), m.wait_s);
  return 1;
}

}  // namespace pkmctl
