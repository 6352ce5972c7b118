// plant_server: the simulated PKM, a shell moving DDS messages to and from SimulatedDrives (the
// drive-bridge seam), LoopPacing and PlantRun. Lockstep, cycle k waits for its command (the state
// is re-sent), so a run is deterministic; realtime, it must arrive by 90 % of the period.
#include <cstdio>

#include "pkm/plant_server/plant_run.h"
#include "plant_component.h"
#include "plant_messages.h"
#include "plant_topics.h"

using namespace pkm;
using namespace std::chrono_literals;
namespace ps = pkm::plant_server;

namespace {
// The run's end: its result for pkmctl (topic and stdout), one last state beyond the end (the
// run is over), the node's final state and log line. `k`: the cycles run.
void report(cell::Node& node, ps::PlantTopics& io, const ps::PlantRun& run,
            const ps::RunTotals& totals, msg::JointState& st, int k) {
  io.result.write(ps::to_result(totals, node.robot_id(), cell::now_ns()));
  st.seq(std::uint64_t(node.samples()));
  for (int i = 0; i < 5; ++i, std::this_thread::sleep_for(20ms)) io.states.write(st);
  std::fputs(ps::result_line(totals).c_str(), stdout);
  node.set_cycle(std::uint64_t(k), k - 1);
  node.set_state(totals.fault ? msg::NODE_FAULT : msg::NODE_STOPPED,
                 std::to_string(totals.missed_commands) + " missed commands");
  node.log().info(
      "cycle {}: done, {} missed commands ({} of them took a late one), the clock slipped {} "
      "times ({:.3f} ms), {} cycles unscored (their setpoints never came)",
      k, totals.missed_commands, run.late_commands(), totals.clock_slips, totals.slipped_ms,
      run.skipped());
}
}  // namespace

namespace {

// One plant cycle k, in its steps: the drives' encoders into the state, the state out and the
// command that answers it in (lockstep: re-sent until it comes; realtime: by the command
// deadline), the drives take it (or its absence) through the link's loss model, the efforts go to
// the motors and the cycle is scored once its setpoint is in. RT after construction: nothing
// allocates in a step (the notices' text aside, raised only on a stop).
class PlantCycle {
 public:
  PlantCycle(cell::Node& node, ps::SimulatedDrives& drives, ps::PlantRun& run, ps::PlantTopics& io)
      : node_(node),
        drives_(drives),
        run_(run),
        io_(io),
        n_(drives.actuator_count()),
        hold_cycles_(node.graph().hold_cycles()),
        realtime_(node.realtime()),
        link_(drives.plant().realism().command_loss, node.dt(), hold_cycles_),
        pacing_(realtime_, node.dt(), node.graph().spec().plant().lockstep_max_rate_hz(),
                ps::steady_loop_clock()),
        st_(ps::make_state(node.robot_id(), n_, drives.pose_dof(), drives.status_word())) {}

  /// The drives' encoders at cycle k into the state; false when the plant cannot go on (the
  /// platform left its workspace: a category-0 stop; the integration failed).
  bool read(int k) {
    if (const auto s = pacing_.begin_cycle(k); s.worth_logging)
      node_.log().warn("cycle {}: {:.3f} ms late, the simulated clock slips ({} so far)", k,
                       s.late.count() * 1e-6, pacing_.clock_slips());
    const auto read = drives_.read_encoders(k * node_.dt(), encoders_);
    if (read == ps::ReadStatus::kOk) return ps::to_state(k, k * node_.dt(), encoders_, st_), true;
    if (read == ps::ReadStatus::kOutOfWorkspace)
      node_.raise(msg::REASON_WORKSPACE_LIMIT, msg::STOP_CAT0,
                  "the simulated platform left its workspace: run stopped", std::uint64_t(k));
    else
      node_.log().critical("cycle {}: plant integration failed, torque off", k - 1);
    return false;
  }

  /// State k out, its command in; false when the loop stopped before lockstep's came.
  bool exchange(int k) {
    a_.answered = a_.supervisor_lost = false;
    if (realtime_ && k > 0) return exchange_realtime(k), true;
    // Lockstep: re-send the (best-effort) state until its command arrives. Realtime's cycle 0
    // too: the clock starts with every node answering, not with a controller still loading.
    auto& loop = node_.loop();
    while (!a_.answered && !loop.stopped()) {
      send_state();
      for (const auto resend = std::chrono::steady_clock::now() + 20ms;
           !a_.answered && std::chrono::steady_clock::now() < resend && !loop.stopped();) {
        loop.wait(2ms);
        answer(k);
        node_.set_cycle(std::uint64_t(k), k);
        (void)node_.poll();
      }
    }
    if (a_.answered && k == 0) pacing_.first_cycle_answered();
    return a_.answered;
  }

  /// The drives take the cycle's command, or its absence: realtime, with none in time, the
  /// newest late one at its age; then the link's seeded loss model (CommandLink).
  void arrive(int k) {
    const bool late =
        realtime_ && !a_.answered && io_.take_late(link_.applied_seq(), link_.oldest(k), cmd_);
    const auto taken = link_.take(k, static_cast<long long>(cmd_.seq()), a_.answered, late, cmd_);
    a_.answered = taken.answered, a_.late = taken.late;
    if (!a_.answered) node_.count_deadline_miss();
    a_.mode = int(cmd_.mode());
    a_.command = ps::to_drive_command(cmd_, n_);
    a_.command.age = static_cast<int>(taken.age);
    a_.command_writers = io_.commands.core().matched();
    for (const auto& x : ps::notices(run_.arrive(a_), hold_cycles_))
      if (x.torque_off)
        node_.raise(ps::reason_of(x.kind), msg::STOP_CAT0, x.text, k, -1, x.value, x.limit);
      else
        node_.log().log(x.warning ? spdlog::level::warn : spdlog::level::info, "cycle {}: {}", k,
                        x.text);
  }

  /// The efforts to the motors; the cycle is scored when its setpoint is in (the drives wait for
  /// none in realtime, and lockstep at most 1 s: a trajectory late by a whole window, or gone,
  /// costs the score cycles). The drives' report goes out with the next state.
  void apply(int k) {
    run_.apply(k);
    score();
    for (const auto give_up = std::chrono::steady_clock::now() + (realtime_ ? 0s : 1s);
         run_.must_wait_for_setpoints() && !node_.loop().stopped(); score())
      if (std::chrono::steady_clock::now() < give_up)
        node_.loop().wait(2ms);
      else
        run_.skip_oldest();
    ps::to_state_report(drives_.status_word(), drives_.applied(), st_);
  }

  /// The cycles whose setpoints are in, in cycle order.
  void score() {
    io_.take_all();
    run_.score_available(
        [&](long long i) { return io_.buffer.has(i) ? &io_.buffer.at(i) : nullptr; });
  }
  const ps::LoopPacing& pacing() const { return pacing_; }
  msg::JointState& state() { return st_; }

  /// This plant's process is ending: its states ask the supervisor for a category 1 stop
  /// (STATE_FLAG_SHUTDOWN), and the run goes on until the drives are off.
  void ask_to_stop(int k) {
    if (asked_) return;
    asked_ = true;
    node_.log().warn(
        "cycle {}: ending: the supervisor is asked for a category 1 stop; running "
        "until the drives are off",
        k);
  }
  /// The run is over before its end: the drives are off, and the supervisor said the cell is
  /// ending (COMMAND_CONTROL_ENDING) or this plant asked for it.
  bool run_over() const {
    const bool off = !(st_.flags() & msg::STATE_FLAG_TORQUE_ON);
    return off && (asked_ || (a_.answered && (cmd_.control() & msg::COMMAND_CONTROL_ENDING)));
  }

 private:
  void send_state() {
    if (asked_) st_.flags(st_.flags() | msg::STATE_FLAG_SHUTDOWN);
    st_.stamp_ns(cell::now_ns()), io_.states.write(st_);
  }
  void answer(int k) {  // only the command that answers state k of this robot
    if (io_.take_answer(k, n_, cmd_))
      a_.answered = true, a_.latency_ns = cell::now_ns() - st_.stamp_ns();
  }
  void exchange_realtime(int k) {  // the command for state k by the cycle's command deadline
    auto& loop = node_.loop();
    send_state();
    for (answer(k); !a_.answered && !loop.stopped(); answer(k)) {
      if (std::chrono::steady_clock::now() >= pacing_.command_deadline()) break;
      loop.wait(pacing_.command_deadline() - std::chrono::steady_clock::now());
    }
    node_.set_cycle(std::uint64_t(k), k);
    a_.supervisor_lost = node_.poll({}, "command").liveliness_lost > 0;
  }

  cell::Node& node_;
  ps::SimulatedDrives& drives_;
  ps::PlantRun& run_;
  ps::PlantTopics& io_;
  const int n_, hold_cycles_;
  const bool realtime_;
  sim::CommandLink<msg::Command> link_;
  ps::LoopPacing pacing_;
  msg::JointState st_;
  msg::Command cmd_;
  ps::Encoders encoders_;
  ps::PlantRun::Arrival a_;
  bool asked_ = false;
};

}  // namespace

static int run_plant_server(cell::Node& node) {
  auto& log = node.log();
  // Its progress paces the trajectory's stream (runtime::kSetpointWindow ahead of it): reported
  // every 20 ms, and every quarter window — in lockstep a 20 ms period alone capped the cell at
  // one window per period (≈ 50 000 cycles/s, less as the status ages: 1/7 of in-process).
  node.set_status_period(20ms);
  node.set_status_every(runtime::kSetpointWindow / 4);
  auto& loop = node.loop();
  const int samples = node.samples();
  // Who reads the state: every controller, the supervisor and the logger (or --state-readers).
  const int state_readers = node.options().state_readers > 0
                                ? node.options().state_readers
                                : int(node.graph().nodes_of(config::CONTROLLER).size()) + 2;
  const auto drives =
      ps::simulated_drives_for(node.scenario(), node.dt(), node.graph().hold_cycles());
  if (!drives) {
    log.critical("cycle 0: the trajectory's start pose is unreachable");
    return 1;
  }
  ps::PlantRun run(*drives, node.options().record);
  ps::PlantTopics io(node);
  io.wait_for_start(node, state_readers);
  if (node.open_ended())
    log.info("cycle 0: supervisor ready, running until the cell is stopped, in {}",
             node.realtime() ? "realtime" : "lockstep");
  else
    log.info("cycle 0: supervisor ready, running {} samples in {}", samples,
             node.realtime() ? "realtime" : "lockstep");
  node.set_state(msg::NODE_RUNNING, node.realtime() ? "realtime" : "lockstep");
  // From here on SIGTERM/SIGINT ask for a stop to rest first (PlantCycle::ask_to_stop).
  loop.set_on_shutdown(runtime::NodeLoop::OnShutdown::kBringToRest);
  PlantCycle cycle(node, *drives, run, io);
  bool fault = false, at_rest = false;
  int k = 0;
  for (; k < samples && !loop.stopped(); ++k) {
    if (loop.shutdown_requested()) cycle.ask_to_stop(k);
    if (!cycle.read(k)) {
      fault = true;
      break;
    }
    if (!cycle.exchange(k)) break;
    cycle.arrive(k);
    cycle.apply(k);
    if (cycle.run_over()) {
      node.log().info("cycle {}: the cell is ending and the drives are off: the run ends here", k);
      ++k;
      at_rest = true;
      break;
    }
  }
  const auto until = std::chrono::steady_clock::now() + 1s;  // the last setpoints on their way
  for (cycle.score();
       run.unscored() && !loop.stopped() && std::chrono::steady_clock::now() < until;)
    loop.wait(2ms), cycle.score();
  report(node, io, run, run.totals(fault, cycle.pacing()), cycle.state(), k);
  // An open-ended run (a cell that stays up) ends when it is stopped: done, if at rest.
  if (node.open_ended()) return fault || !at_rest ? 1 : 0;
  return fault || k < samples ? 1 : 0;
}

const pkm::cell::Component pkm::plant_server::kPlantServer{
    pkm::config::PLANT_SERVER, "[--record CSV] [--state-readers N]", run_plant_server};
