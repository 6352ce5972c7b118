// pkmctl monitor: a live terminal dashboard of a running cell — every node with its state, cycle,
// cycle rate, deadline misses and events; the platform's tracking error; the commanded efforts
// against the drives' limits; the newest events. Refreshes in place (ANSI, works over ssh), 5 Hz;
// q or Ctrl-C quits; --once prints one frame (for scripts).
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <deque>
#include <map>
#include <optional>
#include <string>

#include <pkm/msg/pkm_msgs.h>

#include "cell_target.h"
#include "commands.h"
#include "pkm/config/text_proto.h"
#include "pkm/robots/catalogue.h"
#include "pkm/runtime/endpoint.h"
#include "pkm/runtime/node_loop.h"

namespace pkmctl {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

const char* state_text(pkm::msg::NodeState s) {
  static const char* names[] = {"starting", "ready",    "running", "standby",
                                "holding",  "stopping", "stopped", "fault"};
  const auto i = static_cast<unsigned>(s);
  return i < 8 ? names[i] : "unknown";
}
const char* mode_text(pkm::msg::CommandMode m) {
  return m == pkm::msg::MODE_RUN ? "run" : m == pkm::msg::MODE_HOLD ? "hold" : "torque off";
}
const char* stop_text(pkm::msg::StopCategory s) {
  static const char* names[] = {"", "category 0", "category 1", "category 2"};
  const auto i = static_cast<unsigned>(s);
  return i < 4 ? names[i] : "";
}

// What the dashboard knows, from the samples it took; render() draws it.
struct Dashboard {
  struct Node {
    pkm::msg::NodeStatus status;
    std::uint64_t rate_cycle = 0;
    std::int64_t rate_at_ns = 0;
    double rate = 0;  // cycles/s over the last second or so
  };
  std::map<std::string, Node> nodes;
  std::optional<pkm::msg::JointState> state;
  std::optional<pkm::msg::Command> command;
  std::map<std::uint64_t, pkm::msg::Setpoint> setpoints;  // by index, the newest few thousand
  std::deque<pkm::msg::Event> events;
  double error_mm = NAN, max_error_mm = 0;
  // The setpoints are offsets from the robot's home pose: the graph's robot tells where that is.
  std::optional<pkm::robots::ParallelRobot> robot;

  void add(const pkm::msg::NodeStatus& s) {
    auto& n = nodes[s.node().c_str()];
    // The rate over the node's own clock (its status stamps): a late joiner receives the node's
    // recent statuses at once, which by arrival time would look like a burst of cycles.
    if (n.rate_at_ns == 0 || s.cycle() < n.rate_cycle || s.stamp_ns() < n.rate_at_ns) {
      n.rate_at_ns = s.stamp_ns();
      n.rate_cycle = s.cycle();
    } else if (s.stamp_ns() - n.rate_at_ns > 900'000'000) {
      n.rate = static_cast<double>(s.cycle() - n.rate_cycle) /
               (static_cast<double>(s.stamp_ns() - n.rate_at_ns) * 1e-9);
      n.rate_at_ns = s.stamp_ns();
      n.rate_cycle = s.cycle();
    }
    n.status = s;
  }
  void add(const pkm::msg::SetpointBatch& b) {
    const auto n = std::min<std::uint32_t>(b.count(), pkm::msg::MAX_SETPOINT_BATCH);
    for (std::uint32_t i = 0; i < n; ++i) setpoints[b.samples()[i].index()] = b.samples()[i];
    while (setpoints.size() > 4000) setpoints.erase(setpoints.begin());
  }
  void add(const pkm::msg::JointState& s) {
    state = s;
    // The tracking error of the state against its own setpoint (translation, mm).
    const auto it = setpoints.find(s.seq());
    if (it == setpoints.end() || !robot || s.pose_count() != robot->num_dof()) return;
    pkm::PoseVector X(robot->num_dof());
    for (int a = 0; a < robot->num_dof(); ++a) X[a] = s.x()[a];
    const pkm::Xyza offset = robot->offset_from_pose(X);
    double e2 = 0;
    for (int a = 0; a < 3; ++a) e2 += std::pow(offset[a] - it->second.xd()[a], 2);
    error_mm = 1e3 * std::sqrt(e2);
    if (s.flags() & pkm::msg::STATE_FLAG_TORQUE_ON) max_error_mm = std::max(max_error_mm, error_mm);
  }
  void add(const pkm::msg::Command& c) { command = c; }
  void add(const pkm::msg::Event& e) {
    events.push_back(e);
    while (events.size() > 6) events.pop_front();
  }

  std::vector<std::string> render(const CellTarget& t, int width) const {
    std::vector<std::string> out;
    char line[512];
    const std::time_t now = std::time(nullptr);
    char clock[16];
    std::strftime(clock, sizeof clock, "%H:%M:%S", std::localtime(&now));
    std::snprintf(line, sizeof line,
                  "pkm-cell monitor  %s  domain %d  prefix %s%s%s  %s   (q quits)",
                  t.graph ? t.graph->name().c_str() : "", t.domain, t.prefix.c_str(),
                  t.host.empty() ? "" : "  host ", t.host.c_str(), clock);
    out.push_back(line);
    out.push_back("");
    std::snprintf(line, sizeof line, "%-16s %-9s %10s %9s %9s %7s  %s", "NODE", "STATE", "CYCLE",
                  "RATE/s", "DEADLINE", "EVENTS", "DETAIL");
    out.push_back(line);
    if (nodes.empty()) out.push_back("(no node reports yet)");
    for (const auto& [name, n] : nodes) {
      std::snprintf(line, sizeof line, "%-16s %-9s %10llu %9.1f %9llu %7llu  %s", name.c_str(),
                    state_text(n.status.state()), (unsigned long long)n.status.cycle(), n.rate,
                    (unsigned long long)n.status.deadline_misses(),
                    (unsigned long long)n.status.events(), n.status.detail().c_str());
      out.push_back(line);
    }
    out.push_back("");
    if (state) {
      std::snprintf(
          line, sizeof line,
          "state seq %llu  t %.3f s  torque %s%s   tracking error %.3f mm (max %.3f mm)%s",
          (unsigned long long)state->seq(), state->sim_time_s(),
          state->flags() & pkm::msg::STATE_FLAG_TORQUE_ON ? "on" : "off",
          state->flags() & pkm::msg::STATE_FLAG_DRIVE_FAULT ? "  DRIVE FAULT" : "", error_mm,
          max_error_mm, robot ? "" : " (needs --graph: the robot)");
      out.push_back(line);
    } else {
      out.push_back("state: none yet");
    }
    if (command) {
      std::snprintf(line, sizeof line,
                    "command seq %llu  mode %s   efforts against the drives' limits:",
                    (unsigned long long)command->seq(), mode_text(command->mode()));
      out.push_back(line);
      const int bar = std::max(10, std::min(40, width - 40));
      for (int i = 0; i < command->actuator_count() && i < 6; ++i) {
        const double tau = command->tau()[i];
        const double limit = tau >= 0 ? command->tau_max()[i] : -command->tau_min()[i];
        const double share = limit > 0 ? std::abs(tau) / limit : 0;
        const int filled = static_cast<int>(std::lround(std::min(1.0, share) * bar));
        std::snprintf(line, sizeof line, "  %d %+10.4f  [%s%s] %5.1f %%", i + 1, tau,
                      std::string(filled, '#').c_str(), std::string(bar - filled, '.').c_str(),
                      100 * share);
        out.push_back(line);
      }
    }
    out.push_back("");
    out.push_back("newest events:");
    if (events.empty()) out.push_back("  (none)");
    for (const auto& e : events) {
      std::snprintf(line, sizeof line, "  seq %-8llu %-12s %-10s %s", (unsigned long long)e.seq(),
                    e.node().c_str(), stop_text(e.stop()), e.text().c_str());
      out.push_back(line);
    }
    for (auto& l : out)
      if (static_cast<int>(l.size()) > width) l.resize(width);
    return out;
  }
};

// The terminal in non-canonical mode (a key is read at once, not echoed); restored on exit.
class RawTerminal {
 public:
  RawTerminal() {
    if (!isatty(0) || tcgetattr(0, &saved_) != 0) return;
    termios raw = saved_;
    raw.c_lflag &= ~(ICANON | ECHO);
    raw.c_cc[VMIN] = 0;
    raw.c_cc[VTIME] = 0;
    active_ = tcsetattr(0, TCSANOW, &raw) == 0;
  }
  ~RawTerminal() {
    if (active_) tcsetattr(0, TCSANOW, &saved_);
  }
  bool quit_pressed() const {
    pollfd p{0, POLLIN, 0};
    char c = 0;
    return active_ && poll(&p, 1, 0) > 0 && read(0, &c, 1) == 1 && (c == 'q' || c == 'Q');
  }

 private:
  termios saved_{};
  bool active_ = false;
};

int terminal_width() {
  const char* cols = std::getenv("COLUMNS");
  if (cols && std::atoi(cols) > 20) return std::atoi(cols);
  return 120;
}

}  // namespace

int monitor_command(const std::vector<std::string_view>& arguments) {
  std::vector<std::string_view> args = arguments;
  const CellTarget t = parse_cell_target(args);
  bool once = false;
  for (const auto a : args) {
    if (a == "--once")
      once = true;
    else
      throw pkm::config::ConfigError("unexpected argument '" + std::string(a) +
                                     "' (see pkmctl monitor --help)");
  }
  pkm::runtime::Participant participant(t.participant("pkmctl-monitor"));
  using pkm::runtime::TopicKind;
  pkm::runtime::Reader<pkm::msg::NodeStatus> statuses(participant, "status", TopicKind::kStatus);
  pkm::runtime::Reader<pkm::msg::Event> events(participant, "events", TopicKind::kEvent);
  pkm::runtime::Reader<pkm::msg::JointState> states(participant, "state", TopicKind::kState);
  pkm::runtime::Reader<pkm::msg::SetpointBatch> setpoints(participant, "setpoint",
                                                          TopicKind::kSetpoint);
  pkm::runtime::Reader<pkm::msg::Command> commands(participant, "command", TopicKind::kCommand);
  pkm::runtime::NodeLoop loop;
  loop.handle_shutdown_signals();
  using Wake = pkm::runtime::NodeLoop::Wake;
  // Taken in batches at the refresh: the 1 kHz topics never wake the monitor per sample.
  for (auto* core :
       {&statuses.core(), &events.core(), &states.core(), &setpoints.core(), &commands.core()})
    loop.watch(*core, Wake::kOnTimeout);
  Dashboard board;
  if (t.graph) board.robot.emplace(t.graph->scenario().robot());
  RawTerminal terminal;
  const bool tty = isatty(1);
  const auto started = Clock::now();
  auto next_frame = started + (once ? 1500ms : 200ms);
  bool first = true;
  while (!loop.stopped() && !terminal.quit_pressed()) {
    loop.wait(20ms);
    (void)loop.drain_events();
    pkm::msg::NodeStatus s;
    while (statuses.take(s)) board.add(s);
    pkm::msg::SetpointBatch sp;
    while (setpoints.take(sp)) board.add(sp);
    pkm::msg::JointState st;
    while (states.take(st)) board.add(st);
    pkm::msg::Command c;
    while (commands.take(c)) board.add(c);
    pkm::msg::Event e;
    while (events.take(e)) board.add(e);
    if (Clock::now() < next_frame) continue;
    next_frame += 200ms;
    std::string frame;
    if (tty) frame += first ? "\x1b[2J\x1b[H" : "\x1b[H";
    for (const auto& l : board.render(t, terminal_width())) frame += l + (tty ? "\x1b[K\n" : "\n");
    if (tty) frame += "\x1b[J";
    std::fputs(frame.c_str(), stdout);
    std::fflush(stdout);
    first = false;
    if (once) break;
  }
  return 0;
}

}  // namespace pkmctl
