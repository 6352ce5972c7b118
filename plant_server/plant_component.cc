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

static int run_plant_server(cell::Node& node) {
  auto& log = node.log();
  // Its progress paces the trajectory's stream (runtime::kSetpointWindow).
  node.set_status_period(20ms);
  auto& loop = node.loop();
  const int samples = node.samples(), hold_cycles = node.graph().hold_cycles();
  const bool realtime = node.realtime();
  // Who reads the state: every controller, the supervisor and the logger (or --state-readers).
  const int state_readers = node.options().state_readers > 0
                                ? node.options().state_readers
                                : int(node.graph().nodes_of(config::CONTROLLER).size()) + 2;
  const auto drives = ps::simulated_drives_for(node.scenario(), node.dt(), hold_cycles);
  if (!drives) {
    log.critical("cycle 0: the trajectory's start pose is unreachable");
    return 1;
  }
  const int n = drives->actuator_count(), m = drives->pose_dof();
  ps::PlantRun run(*drives, node.options().record);
  sim::CommandLink<msg::Command> link(drives->plant().realism().command_loss, node.dt(),
                                      hold_cycles);
  ps::PlantTopics io(node);
  io.wait_for_start(node, state_readers);
  log.info("cycle 0: supervisor ready, running {} samples in {}", samples,
           realtime ? "realtime" : "lockstep");
  node.set_state(msg::NODE_RUNNING, realtime ? "realtime" : "lockstep");
  msg::JointState st = ps::make_state(node.robot_id(), n, m, drives->status_word());
  msg::Command cmd;
  auto send_state = [&] { st.stamp_ns(cell::now_ns()), io.states.write(st); };
  ps::Encoders encoders;
  ps::PlantRun::Arrival a;
  bool fault = false;
  ps::LoopPacing pacing(realtime, node.dt(), node.graph().spec().plant().lockstep_max_rate_hz(),
                        ps::steady_loop_clock());
  auto score = [&] {  // the cycles whose setpoints are in, in cycle order
    io.take_all();
    run.score_available([&](long long i) { return io.buffer.has(i) ? &io.buffer.at(i) : nullptr; });
  };
  int k = 0;
  for (; k < samples && !loop.stopped(); ++k) {
    if (const auto s = pacing.begin_cycle(k); s.worth_logging)
      log.warn("cycle {}: {:.3f} ms late, the simulated clock slips ({} so far)", k,
               s.late.count() * 1e-6, pacing.clock_slips());
    if (const auto read = drives->read_encoders(k * node.dt(), encoders);
        read != ps::ReadStatus::kOk) {
      if (read == ps::ReadStatus::kOutOfWorkspace)
        node.raise(msg::REASON_WORKSPACE_LIMIT, msg::STOP_CAT0,
                   "the simulated platform left its workspace: run stopped", std::uint64_t(k));
      else
        log.critical("cycle {}: plant integration failed, torque off", k - 1);
      fault = true;
      break;
    }
    ps::to_state(k, k * node.dt(), encoders, st);
    a.answered = a.supervisor_lost = false;
    auto answer = [&] {  // only the command that answers state k of this robot
      if (io.take_answer(k, n, cmd))
        a.answered = true, a.latency_ns = cell::now_ns() - st.stamp_ns();
    };
    if (!realtime || k == 0) {
      // Lockstep: re-send the (best-effort) state until its command arrives. Realtime's cycle 0
      // too: the clock starts with every node answering, not with a controller still loading.
      while (!a.answered && !loop.stopped()) {
        send_state();
        for (const auto resend = std::chrono::steady_clock::now() + 20ms;
             !a.answered && std::chrono::steady_clock::now() < resend && !loop.stopped();) {
          loop.wait(2ms);
          answer();
          node.set_cycle(std::uint64_t(k), k);
          (void)node.poll();
        }
      }
      if (!a.answered) break;
      if (k == 0) pacing.first_cycle_answered();
    } else {  // realtime: the command for state k must arrive by the cycle's command deadline
      send_state();
      for (answer(); !a.answered && !loop.stopped(); answer()) {
        if (std::chrono::steady_clock::now() >= pacing.command_deadline()) break;
        loop.wait(pacing.command_deadline() - std::chrono::steady_clock::now());
      }
      node.set_cycle(std::uint64_t(k), k);
      a.supervisor_lost = node.poll({}, "command").liveliness_lost > 0;
    }
    // Realtime, no answer in time: the newest late one, run by the drives at its age; then the
    // link's seeded loss model (CommandLink).
    const bool late =
        realtime && !a.answered && io.take_late(link.applied_seq(), link.oldest(k), cmd);
    const auto taken = link.take(k, static_cast<long long>(cmd.seq()), a.answered, late, cmd);
    a.answered = taken.answered, a.late = taken.late;
    if (!a.answered) node.count_deadline_miss();
    a.mode = int(cmd.mode());
    a.command = ps::to_drive_command(cmd, n);
    a.command.age = static_cast<int>(taken.age);
    a.command_writers = io.commands.core().matched();
    for (const auto& x : ps::notices(run.arrive(a), hold_cycles))
      if (x.torque_off)
        node.raise(ps::reason_of(x.kind), msg::STOP_CAT0, x.text, k, -1, x.value, x.limit);
      else
        log.log(x.warning ? spdlog::level::warn : spdlog::level::info, "cycle {}: {}", k, x.text);
    run.apply(k);  // scored when its setpoint is in; the drives wait for none in realtime, and
    // lockstep at most 1 s (a trajectory late by a whole window, or gone, costs the score cycles)
    score();
    for (const auto give_up = std::chrono::steady_clock::now() + (realtime ? 0s : 1s);
         run.must_wait_for_setpoints() && !loop.stopped(); score())
      if (std::chrono::steady_clock::now() < give_up)
        loop.wait(2ms);
      else
        run.skip_oldest();
    ps::to_state_report(drives->status_word(), drives->applied(), st);
  }
  const auto until = std::chrono::steady_clock::now() + 1s;  // the last setpoints on their way
  for (score(); run.unscored() && !loop.stopped() && std::chrono::steady_clock::now() < until;)
    loop.wait(2ms), score();
  report(node, io, run, run.totals(fault, pacing), st, k);
  return fault || k < samples ? 1 : 0;
}

const pkm::cell::Component pkm::plant_server::kPlantServer{
    pkm::config::PLANT_SERVER, "plant_server", "[--record CSV] [--state-readers N]",
    run_plant_server};
