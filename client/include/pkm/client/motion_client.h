#pragma once
// An application's side of an open-ended cell (a scenario without a trajectory): it sends
// motions on the cell's `goal` topic and follows their answers on `goal_status` — refused with
// the reason, queued, active, succeeded, replaced or canceled. The trajectory node checks each
// goal's whole path on the robot's model before it moves anything (nodes/cell/goal_desk.h).
// `pkmctl move` is this client on the command line; examples/goal_client shows it in a program
// built against the installed package (find_package(pkm_cell)).
//
//   pkm::client::MotionClient cell({.robot = "delta"}, "vision");
//   if (!cell.connect(5s)) …                       // no open-ended cell on the domain
//   const auto id = cell.send(cell.move_to({0.03, 0, -0.02, 0}, 0.5));
//   const auto end = cell.wait(id, 10s);          // its last status
//   end && end->state() == pkm::msg::GOAL_SUCCEEDED
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <pkm/msg/pkm_msgs.h>

#include "pkm/types.h"

#include "pkm/runtime/endpoint.h"
#include "pkm/runtime/node_loop.h"
#include "pkm/runtime/participant.h"

namespace pkm::client {

/// Where a cell is: its robot (as its scenario names it), DDS domain and topic prefix, and how
/// this host reaches it (the loopback configuration by default).
struct CellAddress {
  std::string robot = "delta";
  int domain = 0;
  std::string prefix = "cell/";
  runtime::DdsBackend backend = runtime::DdsBackend::kDefault;
  std::string profile_file = {};  ///< "" : $PKM_DDS_PROFILE / $PKM_CYCLONE_CONFIG, else loopback
  std::string profile_xml = {};   ///< a host's own configuration (deploy/), instead of the file
  runtime::SecurityFiles security = {};  ///< under DDS Security: the operator's identity
};

/// How a way-point's segment is timed: a duration, or (duration 0) bounds on the platform's
/// motion (0: that one unbounded).
struct Timing {
  double duration_s = 0;
  double max_velocity = 0, max_acceleration = 0, max_jerk = 0;  ///< m/s, m/s², m/s³ per axis
};

/// A way-point timed by `timing` (its place still to set).
msg::GoalPoint timed_point(const Timing& timing);

const char* to_string(msg::GoalState state) noexcept;
/// Refused, succeeded, replaced, canceled or aborted: no later status comes for that goal.
bool is_final(msg::GoalState state) noexcept;

class MotionClient {
 public:
  /// A participant on `cell`'s domain named `name` (statuses echo "<name>-<pid>"). Throws
  /// runtime::RuntimeError when DDS cannot start.
  MotionClient(const CellAddress& cell, const std::string& name);
  /// The same with a participant configured in full (a tool's, with its user data), for
  /// `robot`'s goals; the participant's node name is the client's name.
  MotionClient(runtime::ParticipantConfig participant, const std::string& robot);
  MotionClient(const MotionClient&) = delete;
  MotionClient& operator=(const MotionClient&) = delete;

  /// Waits until the cell takes goals: `goal_readers` readers of `goal` matched (the trajectory
  /// node, and each logger when every copy must be recorded) and a writer of `goal_status`.
  /// False when that does not happen within `timeout`.
  bool connect(std::chrono::milliseconds timeout, int goal_readers = 1);

  /// A goal of one or more way-points (task space: offsets from home, x, y, z [m], α [rad]).
  static msg::MotionGoal move_to(const std::vector<Xyza>& offsets, const Timing& timing);
  static msg::MotionGoal move_to(const Xyza& offset, const Timing& timing) {
    return move_to(std::vector<Xyza>{offset}, timing);
  }
  /// The same in joint space: each way-point one position per actuator (rad or m).
  static msg::MotionGoal move_joints(const std::vector<std::vector<double>>& points,
                                     const Timing& timing);
  /// `goal` made to replace what runs from cycle `at_cycle` (0: as soon as it can).
  static msg::MotionGoal replacing(msg::MotionGoal goal, std::uint64_t at_cycle = 0);
  /// A smooth stop to rest within the bounds (0: the cell's firm stop); every goal not done is
  /// canceled.
  static msg::MotionGoal cancel(double max_acceleration = 0, double max_jerk = 0);

  /// Sends `goal` (robot, client and a fresh goal id filled in when 0); its goal id. Until the
  /// cell answers it, next_status() and wait() send it again every kResendAfter: a goal reader
  /// that matched this writer only after the write (the trajectory node's, when a logger's
  /// matched first) never gets it — `goal` is volatile, so that a restarted trajectory node does
  /// not run old goals — and the cell answers a goal it already took with its status.
  std::uint64_t send(msg::MotionGoal goal);
  static constexpr std::chrono::milliseconds kResendAfter{500};
  /// The next status of one of this client's goals, waiting up to `timeout`.
  std::optional<msg::GoalStatus> next_status(std::chrono::milliseconds timeout);
  /// Waits for goal `id`'s end; its last status (nullopt: none within `timeout`). Every status
  /// of it on the way goes to `on_status`; those of this client's other goals are kept for
  /// their own wait.
  std::optional<msg::GoalStatus> wait(
      std::uint64_t id, std::chrono::milliseconds timeout,
      const std::function<void(const msg::GoalStatus&)>& on_status = {});

  const std::string& client_name() const { return client_; }
  std::uint64_t robot_id() const { return robot_id_; }

 private:
  bool ours(const msg::GoalStatus& s) const;
  void take_statuses();
  void resend_unanswered();
  struct Unanswered {
    msg::MotionGoal goal;
    std::chrono::steady_clock::time_point sent;
  };

  runtime::NodeLoop loop_;
  runtime::Participant participant_;
  runtime::Writer<msg::MotionGoal> goals_;
  runtime::Reader<msg::GoalStatus> statuses_;
  std::string client_;
  std::uint64_t robot_id_;
  std::uint64_t next_goal_id_;
  std::deque<msg::GoalStatus> pending_;  // this client's, not yet handed out
  std::vector<Unanswered> unanswered_;   // sent, no status of it yet
};

}  // namespace pkm::client
