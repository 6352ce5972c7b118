#include "pkm/client/waypoint_file.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <vector>

namespace pkm::client {
namespace {

// What a column holds: a task-space axis (0…3), a joint (q1… as 0…5), a time or a duration.
struct Column {
  enum Kind { kAxis, kJoint, kTime, kDuration } kind = kAxis;
  int index = 0;
};

struct Cell {
  std::string text;
  int column = 1;  // 1-based, in characters
};

std::vector<Cell> split(const std::string& line) {
  std::vector<Cell> cells;
  int column = 1;
  std::stringstream in(line);
  for (std::string text; std::getline(in, text, ',');) {
    const auto first = text.find_first_not_of(" \t\r");
    const auto last = text.find_last_not_of(" \t\r");
    cells.push_back({first == std::string::npos ? "" : text.substr(first, last - first + 1),
                     column + static_cast<int>(first == std::string::npos ? 0 : first)});
    column += static_cast<int>(text.size()) + 1;
  }
  return cells;
}

std::optional<double> number(const std::string& text) {
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(x)) return std::nullopt;
  return x;
}

std::optional<Column> column_named(const std::string& name) {
  static const char* axes[] = {"x", "y", "z", "alpha"};
  for (int a = 0; a < 4; ++a)
    if (name == axes[a]) return Column{Column::kAxis, a};
  if (name == "t") return Column{Column::kTime, 0};
  if (name == "duration_s") return Column{Column::kDuration, 0};
  if (name.size() == 2 && name[0] == 'q' && name[1] >= '1' && name[1] <= '0' + msg::MAX_ACTUATORS)
    return Column{Column::kJoint, name[1] - '1'};
  return std::nullopt;
}

class Reader {
 public:
  Reader(std::string path, const Timing& timing) : path_(std::move(path)), timing_(timing) {
    goal_.kind(msg::GOAL_QUEUE);
  }
  [[noreturn]] void fail(int line, int column, const std::string& what) const {
    throw WaypointFileError(path_ + ":" + std::to_string(line) + ":" + std::to_string(column) +
                            ": " + what);
  }
  void header(const std::vector<Cell>& cells, int line);
  void row(const std::vector<Cell>& cells, int line);
  msg::MotionGoal goal() const { return goal_; }
  bool has_header() const { return !columns_.empty(); }

 private:
  std::string path_;
  Timing timing_;
  std::vector<Column> columns_;  // empty: x,y,z[,alpha[,duration_s]]
  double last_time_s_ = 0;
  msg::MotionGoal goal_;
};

void Reader::header(const std::vector<Cell>& cells, int line) {
  bool axes = false, joints = false, time = false;
  for (const auto& c : cells) {
    const auto col = column_named(c.text);
    if (!col)
      fail(line, c.column,
           "unknown column '" + c.text + "'; expected x, y, z, alpha, q1 … q6, t or duration_s");
    axes |= col->kind == Column::kAxis;
    joints |= col->kind == Column::kJoint;
    if (col->kind == Column::kTime || col->kind == Column::kDuration) {
      if (time) fail(line, c.column, "a way-point has one time: t or duration_s");
      time = true;
    }
    columns_.push_back(*col);
  }
  if (axes == joints)
    fail(line, 1,
         "expected task-space columns (x, y, z, alpha) or joint columns (q1 …), not " +
             std::string(axes ? "both" : "neither"));
  goal_.space(joints ? msg::GOAL_JOINT_SPACE : msg::GOAL_TASK_SPACE);
}

void Reader::row(const std::vector<Cell>& cells, int line) {
  if (!has_header() && (cells.size() < 3 || cells.size() > 5))
    fail(line, 1, "expected x,y,z[,alpha[,duration_s]] (or a header naming the columns)");
  if (has_header() && cells.size() != columns_.size())
    fail(line, 1, "expected " + std::to_string(columns_.size()) + " values, as the header");
  if (goal_.count() >= msg::MAX_GOAL_POINTS)
    fail(line, 1, "more than " + std::to_string(msg::MAX_GOAL_POINTS) + " way-points");
  msg::GoalPoint p = timed_point(timing_);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const auto x = number(cells[i].text);
    if (!x) fail(line, cells[i].column, "expected a number, not '" + cells[i].text + "'");
    const Column col = has_header()
                           ? columns_[i]
                           : Column{i < 4 ? Column::kAxis : Column::kDuration, static_cast<int>(i)};
    if (col.kind == Column::kAxis) p.offset()[static_cast<std::size_t>(col.index)] = *x;
    if (col.kind == Column::kJoint) p.joints()[static_cast<std::size_t>(col.index)] = *x;
    if (col.kind == Column::kDuration) p.duration_s(*x);
    if (col.kind == Column::kTime) {
      if (!(*x > last_time_s_))
        fail(
            line, cells[i].column,
            "t must increase (the previous way-point's is " + std::to_string(last_time_s_) + " s)");
      p.duration_s(*x - last_time_s_);
      last_time_s_ = *x;
    }
  }
  goal_.points()[goal_.count()] = p;
  goal_.count(goal_.count() + 1);
}

}  // namespace

msg::MotionGoal read_waypoint_file(const std::string& path, const Timing& timing) {
  std::ifstream in(path);
  if (!in) throw WaypointFileError(path + ": cannot read the way-point file");
  Reader reader(path, timing);
  int line_no = 0;
  bool first = true;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto cells = split(line);
    if (first && !cells.empty() && !number(cells[0].text) && column_named(cells[0].text))
      reader.header(cells, line_no);
    else
      reader.row(cells, line_no);
    first = false;
  }
  if (reader.goal().count() == 0) throw WaypointFileError(path + ": no way-point");
  return reader.goal();
}

}  // namespace pkm::client
