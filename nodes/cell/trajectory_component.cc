// trajectory: streams the scenario's setpoints (index, time, Cartesian sample, joint references)
// ahead of the plant, at most a window ahead of the plant's progress. The progress comes from the
// plant's status (50 Hz while it runs), not from its state: a reader of the 1 kHz state costs every
// cycle a send, a receive-thread wake-up and a context switch or two for nothing, and the window
// (runtime::kSetpointWindow) is many status periods long. A reset re-times the reference (the
// supervisor's resume, trajectory/retimed_reference.h): the setpoints from its resume cycle on
// are streamed again, re-timed, as the resume's segment. The stream goes out in batches
// (SetpointBatcher: whole blocks of MAX_SETPOINT_BATCH indices, so a window's edge never cuts
// one and the same run makes the same batches).
#include <pkm/msg/pkm_msgs.h>

#include "cell_components.h"
#include "pkm/trajectory/retimed_reference.h"
#include "setpoint_stream.h"

using namespace pkm;
using namespace std::chrono_literals;

static int run_trajectory(cell::Node& node) {
  auto& log = node.log();
  auto& loop = node.loop();
  const auto& scenario = node.scenario();
  const auto trajectory = scenario.make_trajectory();
  const auto model = robots::make_robot(scenario.spec().robot());
  const int n = model.num_actuators(), samples = node.samples();
  const double dt = node.dt();
  runtime::Writer<msg::SetpointBatch> setpoints(node.participant(), "setpoint",
                                                runtime::TopicKind::kSetpoint);
  cell::SetpointBatcher batcher(node.robot_id());
  auto write = [&](const msg::SetpointBatch& b) {
    if (!setpoints.write(b))
      log.warn("cycle {}: setpoints {} … {} not written", b.samples()[0].index(),
               b.samples()[0].index(), b.samples()[b.count() - 1].index());
  };
  runtime::Reader<msg::NodeStatus> statuses(node.participant(), "status",
                                            runtime::TopicKind::kStatus);
  runtime::Reader<msg::Resume> resumes(node.participant(), "resume", runtime::TopicKind::kResume);
  loop.watch(statuses);
  loop.watch(resumes);
  trajectory::RetimedReference reference(*trajectory, dt);
  std::uint32_t segment = 0;
  msg::Resume resume;
  const std::string plant = node.graph().nodes_of(config::PLANT_SERVER).front().name;
  long long last_state = -1;                         // the last cycle the plant reported running
  std::int64_t last_progress = 0, last_warning = 0;  // when it last moved on, the last warning
  long long published = 0;
  references::JointReference ref;
  robots::Kinematics k;
  msg::Setpoint sp;
  msg::NodeStatus status;
  log.info("cycle 0: streaming {} samples of {} at {} Hz", samples, trajectory->name(),
           scenario.rate_hz());
  node.set_state(msg::NODE_RUNNING, std::string(trajectory->name()));
  while (!loop.stopped()) {
    while (published < samples &&
           (published <= last_state + runtime::kSetpointWindow || batcher.has_open_batch())) {
      const auto s = reference.sample(published);
      sp.index(static_cast<std::uint64_t>(published));
      sp.time_s(s.time_s);
      sp.robot_id(node.robot_id());
      sp.pose_count(4);
      sp.actuator_count(static_cast<std::uint16_t>(n));
      sp.flags(published == samples - 1 ? msg::SETPOINT_FLAG_LAST : 0);
      sp.segment(segment);
      for (int a = 0; a < 4; ++a) {
        sp.xd()[a] = s.position[a];
        sp.xd_dot()[a] = s.velocity[a];
        sp.xd_ddot()[a] = s.acceleration[a];
      }
      if (references::joint_reference(model, s, ref, k) == robots::GeometryStatus::kOk)
        for (int i = 0; i < n; ++i) {
          sp.qd()[i] = ref.q[i];
          sp.qd_dot()[i] = ref.q_dot[i];
          sp.qd_ddot()[i] = ref.q_ddot[i];
        }
      batcher.add(sp, write);
      ++published;
    }
    loop.wait(20ms);
    bool plant_ended = false;  // stopped or failed: no more cycles to stream for
    while (statuses.take(status)) {
      if (plant != status.node().c_str() || status.state() == msg::NODE_STARTING ||
          status.state() == msg::NODE_READY)
        continue;
      if (static_cast<long long>(status.last_seq()) > last_state) last_progress = cell::now_ns();
      last_state = std::max<long long>(last_state, static_cast<long long>(status.last_seq()));
      plant_ended =
          plant_ended || status.state() == msg::NODE_STOPPED || status.state() == msg::NODE_FAULT;
    }
    while (resumes.take(resume)) {
      if (resume.robot_id() != node.robot_id()) continue;
      PoseVector X = model.home_pose();
      for (int i = 0; i < std::min<int>(resume.pose_count(), X.size()); ++i)
        X[i] = resume.x_from()[i];
      const auto at = static_cast<long long>(resume.resume_seq());
      try {
        reference.resume(static_cast<long long>(resume.pause_seq()), at,
                         static_cast<long long>(resume.reentry_cycles()),
                         model.offset_from_pose(X));
      } catch (const std::exception& e) {
        log.error("cycle {}: resume (segment {}) refused: {}", last_state, resume.segment(),
                  e.what());
        continue;
      }
      segment = resume.segment();
      log.info("cycle {}: re-timed from cycle {} (paused at {}, segment {}): streaming again",
               last_state, at, resume.pause_seq(), segment);
      published = std::min(published, at);
    }
    // The plant reports its progress at 50 Hz: a second without it and the window runs dry.
    if (last_state >= 0 && published < samples && cell::now_ns() - last_progress > 1'000'000'000 &&
        cell::now_ns() - last_warning > 1'000'000'000)
      last_warning = cell::now_ns(),
      log.warn("cycle {}: no progress from the plant for {:.1f} s; setpoints published up to {}",
               last_state, (cell::now_ns() - last_progress) * 1e-9, published - 1);
    node.set_cycle(static_cast<std::uint64_t>(published), last_state);
    (void)node.poll();
    if (last_state >= samples - 1 || plant_ended) break;  // the plant's run is over
  }
  node.set_state(msg::NODE_STOPPED, "published " + std::to_string(published));
  log.info("cycle {}: done, {} setpoints published", last_state, published);
  return 0;
}

const pkm::cell::Component pkm::cell::kTrajectory{pkm::config::TRAJECTORY, "trajectory", "",
                                                  run_trajectory};
