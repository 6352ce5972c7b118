#pragma once
// Opt-in real-time scheduling for a node process (Linux). Fast DDS 2.9 has no thread settings in
// its XML or QoS, but its threads (receive, event, SHM watchdog) inherit the scheduling policy and
// CPU affinity of the thread that creates the participant; so do Cyclone's (recv, recvUC, tev,
// dq.*, gc: checked in /proc). So call this first in main(), before
// the Participant (and before NodeLoop::handle_shutdown_signals(), whose thread inherits too):
//
//   pkm::runtime::RealtimeOptions rt;           // SCHED_FIFO 80, every CPU
//   if (auto err = pkm::runtime::apply_realtime_scheduling(rt); !err.empty())
//     log->warn("running without real-time scheduling: {}", err);
//
// It also moves the threads that already exist in the process, and locks memory if asked.
// Needs root or CAP_SYS_NICE (and RLIMIT_RTPRIO); failing is not fatal: the error is returned.
#include <string>

namespace pkm::runtime {

struct RealtimeOptions {
  int priority = 80;  ///< SCHED_FIFO priority 1..99; 0 = leave the policy alone (affinity only)
  int cpu = -1;       ///< pin every thread to this CPU; -1 = leave the affinity alone
  bool lock_memory = false;  ///< mlockall(MCL_CURRENT | MCL_FUTURE)
  /// Only the calling thread (and the threads it creates later): one component of a process
  /// hosting several (nodes/host), each at its own role's priority.
  bool this_thread_only = false;
};

/// Applies `options` to every thread of the process (or the calling one: this_thread_only) and, by
/// inheritance, to every thread it creates later. Returns "" on success, else what failed (the
/// process keeps running as it was for that step).
std::string apply_realtime_scheduling(const RealtimeOptions& options);
/// Shorthand: SCHED_FIFO `priority`, pinned to `cpu` (-1: not pinned).
std::string apply_realtime_scheduling(int priority, int cpu = -1);

/// Applies "PRIORITY" or "PRIORITY:CPU" (e.g. "80", "80:1"; "" or "0": nothing). Returns "" when
/// nothing was asked or it worked, else the error.
std::string apply_realtime_scheduling_from_string(const std::string& setting);
/// The same with $PKM_RT. Participant's constructor calls it for every node (restricted and per
/// node by PKM_RT_NODES="plant_server,controller=70,…"), so a launcher can turn real-time
/// scheduling on without new command-line options: PKM_RT=80 pkmctl launch …
std::string apply_realtime_scheduling_from_env();

}  // namespace pkm::runtime
