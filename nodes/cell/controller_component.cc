// controller: hosts one law of the scenario; answers every state sample with an effort keyed by
// its id, using the setpoint of the same index (buffered; waiting for it is an underrun). A
// reset re-times the reference (the supervisor's resume): from its cycle on the setpoints are
// the re-timed ones, and the law restarts on the measured state where its reference changes.
// The one the supervisor announces active (topic `active`) reports running; every other one is
// a standby and computes every state all the same, so that it can take over (swap, failover).
// What to answer and when is ControllerSession's (controller_session.h); this moves messages.
#include <signal.h>

#include <chrono>
#include <stdexcept>

#include <pkm/msg/pkm_msgs.h>

#include "cell_components.h"
#include "controller_session.h"

using namespace pkm;
using namespace std::chrono_literals;

static int run_controller(cell::Node& node) {
  auto& loop = node.loop();
  const auto& scenario = node.scenario();
  const std::string id = node.spec().controller_id;
  cell::ControllerSession session(scenario.make_law(node.spec().controller), node.dt(),
                                  scenario.sensors_and_drives(), node.spec().inject,
                                  {id, scenario.robot_name(), node.robot_id(), node.samples(),
                                   node.graph().active_controller() == id},
                                  node.log());
  auto& participant = node.participant();
  runtime::Reader<msg::SetpointBatch> setpoints(participant, "setpoint",
                                                runtime::TopicKind::kSetpoint);
  runtime::Reader<msg::JointState> states(participant, "state", runtime::TopicKind::kState);
  runtime::Writer<msg::Effort> efforts(participant, "effort", runtime::TopicKind::kEffort);
  runtime::Reader<msg::Resume> resumes(participant, "resume", runtime::TopicKind::kResume);
  runtime::Reader<msg::ActiveController> actives(participant, "active",
                                                 runtime::TopicKind::kActive);
  loop.watch(resumes);
  loop.watch(actives);
  loop.watch(setpoints, runtime::Wake::kOnTimeout);  // taken every cycle: no wake-up per sample
  // Alone, the effort leaves from the DDS thread that delivered the state. Composed with the plant
  // that thread is the plant's own (the vendors deliver within a process in the writer's
  // thread): a law stuck in its compute would stall the drives' loop, so its own thread wakes.
  // Unless the process says its controllers run inline (graph process.inline_controllers).
  const auto* process = node.graph().process_of(node.name());
  const bool own_thread = node.composed() && !(process && process->inline_controllers);
  loop.watch(states, own_thread ? runtime::Wake::kOnData : runtime::Wake::kInline);
  loop.watch(efforts);
  msg::Resume resume;
  msg::JointState state;
  msg::ActiveController announced;
  // The cycle: run by this thread after a wake-up (setpoints, requests, the 5 ms timeout) and,
  // where the backend can (Cyclone), by the DDS thread that delivered a state — the effort leaves
  // without waking this thread (NodeLoop::run).
  loop.run(5ms, [&] {
    session.setpoints_of_another_robot(session.setpoints().take_all(setpoints));
    if (session.setpoints().take_resumes(resumes, resume) > 0) session.on_resume(resume);
    while (actives.take(announced)) session.on_active(announced);
    while (states.take(state)) session.on_state(state, cell::ControllerSession::Clock::now());
    switch (session.answer()) {
      case cell::ControllerSession::Action::kRepeat:
        efforts.write(session.effort());
        break;
      case cell::ControllerSession::Action::kNew:
        efforts.write(session.sent());
        break;
      case cell::ControllerSession::Action::kCrash:
        ::raise(SIGKILL);
        break;
      case cell::ControllerSession::Action::kThrow:
        throw std::runtime_error("fault injected (THROW) on state " +
                                 std::to_string(session.last_seq()));
      case cell::ControllerSession::Action::kNone:
        break;
    }
    if (const auto p = session.progress(node.state())) node.set_state(p->first, p->second);
    node.set_cycle(static_cast<std::uint64_t>(session.last_seq() + 1), session.last_seq());
    (void)node.poll();
    return !session.finished(cell::ControllerSession::Clock::now());
  });
  std::this_thread::sleep_for(200ms);  // let the last reliable effort be acknowledged
  node.set_state(msg::NODE_STOPPED, "setpoint underruns " + std::to_string(session.underruns()));
  node.log().info("cycle {}: done, setpoint underruns {}, faults injected {}", session.last_seq(),
                  session.underruns(), session.injected());
  return 0;
}

const pkm::cell::Component pkm::cell::kController{pkm::config::CONTROLLER, "", run_controller};
