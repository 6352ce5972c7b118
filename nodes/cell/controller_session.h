#pragma once
// The controller node's message handling, without DDS: which states it answers (its robot's, each
// new one once, a re-sent one again without recomputing), with which setpoint and reference
// segment, active or standby as the supervisor announces, the injected faults, what state the
// node reports, and when its run is over. The process (controller_main.cc) takes the samples
// from its readers, hands them here and writes what this says to write.
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include <pkm/msg/pkm_msgs.h>
#include <spdlog/spdlog.h>

#include "cell_node.h"
#include "controller_cycle.h"
#include "fault_injector.h"
#include "setpoint_stream.h"

namespace pkm::cell {

class ControllerSession {
 public:
  using Clock = std::chrono::steady_clock;
  /// No state for this long after one came: the plant is gone (a lockstep plant re-sends its
  /// state every 20 ms while it waits) — a controller frozen past the run's end, a plant that
  /// died. Not the state writer unmatched: a partition that heals unmatches it for a while.
  static constexpr std::chrono::seconds kPlantGone{5};

  struct Identity {
    std::string id;     ///< controller_id
    std::string robot;  ///< the robot's name, for messages
    std::uint64_t robot_id = 0;
    int samples = 0;               ///< states of the run (duration × rate + 1)
    bool active_at_start = false;  ///< the graph's active controller, until one is announced
  };
  ControllerSession(std::unique_ptr<controllers::Controller> law, double dt,
                    const sim::SensorActuatorRealism& drives, const config::FaultInjection& inject,
                    Identity who, spdlog::logger& log);

  /// The setpoints held (take them in: SetpointBuffer::take_all, take_resumes).
  SetpointBuffer& setpoints() noexcept { return buffer_; }
  /// `foreign` setpoints of another robot were refused (logged once).
  void setpoints_of_another_robot(int foreign);
  /// The reference is re-timed from `resume`'s cycle on (the newest resume taken).
  void on_resume(const msg::Resume& resume);
  void on_active(const msg::ActiveController& announced);
  void on_state(const msg::JointState& state, Clock::time_point now);

  enum class Action {
    kNone,    ///< nothing to write
    kRepeat,  ///< write effort() again: the plant re-sent the state it answers
    kNew,     ///< write sent(): the answer to a new state (altered if a fault is injected)
    kCrash,   ///< die now (SIGKILL, as kill -9), the state unanswered: the injected CRASH
    kThrow,   ///< throw out of the cycle, the state unanswered: the injected THROW
  };
  /// RT. What this cycle writes, after the states taken.
  Action answer() noexcept;
  const msg::Effort& effort() const noexcept { return effort_; }  ///< the true effort
  const msg::Effort& sent() const noexcept { return sent_; }      ///< what kNew writes

  /// The node's state to report now, if it changed from `current` (starting until it holds the
  /// trajectory's first window, ready, then running or standby from its first answer), with its
  /// detail.
  std::optional<std::pair<msg::NodeState, std::string>> progress(msg::NodeState current) const;
  /// The run is over: the last state answered, the plant's end-of-run state came, or the plant
  /// is gone (logged once).
  bool finished(Clock::time_point now);

  bool active() const noexcept { return active_; }
  long long last_seq() const noexcept { return last_seq_; }
  long long underruns() const noexcept { return underruns_; }
  long long injected() const noexcept { return injected_; }
  ControllerCycle& cycle() noexcept { return cycle_; }

 private:
  ControllerCycle cycle_;
  FaultInjector fault_;
  SetpointBuffer buffer_;
  Identity who_;
  spdlog::logger& log_;
  int n_;
  long long last_seq_ = -1, underruns_ = 0, injected_ = 0, geometry_failures_ = 0;
  bool wrong_robot_reported_ = false, wrong_robot_setpoints_reported_ = false;
  bool pending_ = false, repeated_ = false, active_;
  bool plant_done_ = false, plant_seen_ = false, plant_gone_ = false;
  Clock::time_point last_state_{};
  std::string law_as_;  // "rise as c0": the status detail's start
  msg::JointState state_;
  msg::Effort effort_, sent_;
};

}  // namespace pkm::cell
