// trajectory: streams the scenario's setpoints (index, time, Cartesian sample, joint references)
// ahead of the plant, at most a window ahead of the plant's progress. The progress comes from the
// plant's status (50 Hz while it runs, and every quarter window: lockstep), not from its state: a
// reader of the 1 kHz state costs every cycle a send, a receive-thread wake-up and a context switch
// or two for nothing, and the window (runtime::kSetpointWindow) is many status periods long. A
// reset re-times the reference (the supervisor's resume, trajectory/retimed_reference.h): the
// setpoints from its resume cycle on are streamed again, re-timed, as the resume's segment. What
// goes out when: TrajectoryStream (tested alone); this is its DDS side. An open-ended cell (no
// trajectory) streams the goals an application sends on `goal` (GoalDesk, tested alone), answering
// each on `goal_status`.
#include <optional>

#include <pkm/msg/pkm_msgs.h>

#include "cell_components.h"
#include "goal_desk.h"
#include "trajectory_stream.h"

using namespace pkm;
using namespace std::chrono_literals;

namespace {

// The plant's progress from its status: the newest cycle it reported running, and whether its
// run is over (stopped or failed: no more cycles to stream for).
struct PlantProgress {
  std::string plant;
  long long cycle = -1;
  std::int64_t moved_ns = 0;  // when it last moved on
  bool ended = false;
  void take(runtime::Reader<msg::NodeStatus>& statuses) {
    for (msg::NodeStatus status; statuses.take(status);) {
      if (plant != status.node().c_str() || status.state() == msg::NODE_STARTING ||
          status.state() == msg::NODE_READY)
        continue;
      if (static_cast<long long>(status.last_seq()) > cycle) moved_ns = cell::now_ns();
      cycle = std::max<long long>(cycle, static_cast<long long>(status.last_seq()));
      ended = ended || status.state() == msg::NODE_STOPPED || status.state() == msg::NODE_FAULT;
    }
  }
};

// An open-ended cell's goals: taken from the first cycle not yet streamed, each answered, and
// every change of a goal's state reported as the plant moves on. A stop by the supervisor aborts
// every goal not done (and goals are refused until the reset); a reset holds where the robot
// stands.
class GoalLink {
 public:
  explicit GoalLink(cell::Node& node)
      : node_(node),
        goals_(node.participant(), "goal", runtime::TopicKind::kGoal),
        statuses_(node.participant(), "goal_status", runtime::TopicKind::kGoalStatus),
        events_(node.participant(), "events", runtime::TopicKind::kEvent),
        supervisor_(node.graph().nodes_of(config::SUPERVISOR).front().name) {
    node.loop().watch(goals_);
    node.loop().watch(events_);
    const auto& s = node.scenario();
    desk_.emplace(s.robot(), s.feasibility_parameters(), s.rate_hz(), node.robot_id());
  }
  const trajectory::Trajectory& reference() const { return desk_->reference(); }
  void reset(long long k, const Xyza& at_rest) {
    desk_->reset(k, at_rest);
    node_.log().info("cycle {}: reset: holding ({:.4f}, {:.4f}, {:.4f}) m from home", k, at_rest[0],
                     at_rest[1], at_rest[2]);
  }
  void take(long long earliest_k, long long plant_cycle) {
    for (msg::Event e; events_.take(e);) {
      if (e.stop() == msg::STOP_NONE || supervisor_ != e.node().c_str()) continue;
      desk_->stopped(static_cast<long long>(e.seq()),
                     "stop at cycle " + std::to_string(e.seq()) + ": " + e.text().c_str());
      node_.log().warn("cycle {}: the supervisor stopped the cell ({}): goals not done aborted",
                       plant_cycle, e.text().c_str());
    }
    for (msg::MotionGoal g; goals_.take(g);) {
      const auto answer = desk_->take(g, earliest_k, cell::now_ns());
      write(answer);
      node_.log().info(
          "cycle {}: goal {} of {}: {}{}", plant_cycle, g.goal_id(), g.client().c_str(),
          answer.state() == msg::GOAL_REFUSED ? "refused: " : "taken, cycles ",
          answer.state() == msg::GOAL_REFUSED
              ? std::string(answer.reason().c_str())
              : std::to_string(answer.start_seq()) + " to " + std::to_string(answer.end_seq()));
    }
    if (plant_cycle >= 0)
      desk_->report(plant_cycle, cell::now_ns(), [&](const msg::GoalStatus& s) { write(s); });
  }

 private:
  void write(const msg::GoalStatus& s) {
    if (!statuses_.write(s)) node_.log().warn("goal {}: status not written", s.goal_id());
  }
  cell::Node& node_;
  runtime::Reader<msg::MotionGoal> goals_;
  runtime::Writer<msg::GoalStatus> statuses_;
  runtime::Reader<msg::Event> events_;
  std::string supervisor_;
  std::optional<cell::GoalDesk> desk_;
};

}  // namespace

static int run_trajectory(cell::Node& node) {
  auto& log = node.log();
  auto& loop = node.loop();
  const auto& scenario = node.scenario();
  // A run's own trajectory, or (open-ended) the goals the application sends.
  std::optional<GoalLink> goals;
  if (node.open_ended()) goals.emplace(node);
  const auto own = goals ? nullptr : scenario.make_trajectory();
  const trajectory::Trajectory* trajectory = goals ? &goals->reference() : own.get();
  const auto model = scenario.robot();
  const int samples = node.samples();
  runtime::Writer<msg::SetpointBatch> setpoints(node.participant(), "setpoint",
                                                runtime::TopicKind::kSetpoint);
  runtime::Reader<msg::NodeStatus> statuses(node.participant(), "status",
                                            runtime::TopicKind::kStatus);
  runtime::Reader<msg::Resume> resumes(node.participant(), "resume", runtime::TopicKind::kResume);
  loop.watch(statuses);
  loop.watch(resumes);
  cell::TrajectoryStream stream(*trajectory, model, node.dt(), samples, node.robot_id());
  auto write = [&](const msg::SetpointBatch& b) {
    if (!setpoints.write(b))
      log.warn("cycle {}: setpoints {} … {} not written", b.samples()[0].index(),
               b.samples()[0].index(), b.samples()[b.count() - 1].index());
  };
  PlantProgress plant{node.graph().nodes_of(config::PLANT_SERVER).front().name};
  std::int64_t last_warning = 0;
  if (node.open_ended())
    log.info("cycle 0: streaming {} at {} Hz until the cell is stopped", trajectory->name(),
             scenario.rate_hz());
  else
    log.info("cycle 0: streaming {} samples of {} at {} Hz", samples, trajectory->name(),
             scenario.rate_hz());
  node.set_state(msg::NODE_RUNNING, std::string(trajectory->name()));
  while (!loop.stopped()) {
    stream.fill(plant.cycle, runtime::kSetpointWindow, write);
    loop.wait(20ms);
    plant.take(statuses);
    if (goals) goals->take(stream.published(), plant.cycle);
    for (msg::Resume resume; resumes.take(resume);) {
      if (resume.robot_id() != node.robot_id()) continue;
      try {
        if (goals) {
          goals->reset(static_cast<long long>(resume.resume_seq()), stream.reset_pose(resume));
          stream.restream(resume);
        } else {
          stream.resume(resume);
        }
      } catch (const std::exception& e) {
        log.error("cycle {}: resume (segment {}) refused: {}", plant.cycle, resume.segment(),
                  e.what());
        continue;
      }
      log.info("cycle {}: re-timed from cycle {} (paused at {}, segment {}): streaming again",
               plant.cycle, resume.resume_seq(), resume.pause_seq(), stream.segment());
    }
    // The plant reports its progress at 50 Hz: a second without it and the window runs dry.
    const auto now = cell::now_ns();
    if (plant.cycle >= 0 && stream.published() < samples && now - plant.moved_ns > 1'000'000'000 &&
        now - last_warning > 1'000'000'000)
      last_warning = now,
      log.warn("cycle {}: no progress from the plant for {:.1f} s; setpoints published up to {}",
               plant.cycle, (now - plant.moved_ns) * 1e-9, stream.published() - 1);
    node.set_cycle(static_cast<std::uint64_t>(stream.published()), plant.cycle);
    (void)node.poll();
    if (plant.cycle >= samples - 1 || plant.ended) break;  // the plant's run is over
  }
  node.set_state(msg::NODE_STOPPED, "published " + std::to_string(stream.published()));
  log.info("cycle {}: done, {} setpoints published", plant.cycle, stream.published());
  return 0;
}

const pkm::cell::Component pkm::cell::kTrajectory{pkm::config::TRAJECTORY, "", run_trajectory};
