#pragma once
// [issue 26] Before anything of an effort is looked at: is it from its id's own identity (DDS
// Security: the participant key the configuration names), and from the writer bound to its id
// (WriterBinding)? Refused, on record, when not — an event at most every 100 ms of run time. Two
// writers under one id before the run: the cell does not start. The start (command 0: the
// plant's clock waits for it) waits until every matched effort writer has spoken, so that such
// writers meet at the gate and not in the clocked run. RT: no allocation, no throw.
#include <cstdint>

#include <pkm/msg/pkm_msgs.h>

#include "pkm/supervisor/core_types.h"
#include "pkm/supervisor/writer_binding.h"

namespace pkm::supervisor {

class ControllerSet;
class EventRaiser;
class PlantStates;
class RejectionRecorder;

class WriterGate {
 public:
  WriterGate(const SupervisorConfig& config, const ControllerSet& controllers,
             const PlantStates& states, EventRaiser& events, RejectionRecorder& records,
             SupervisorCounts& counts);

  enum class Admission {
    kAdmitted,         ///< its own writer and identity (or not known: writer 0)
    kRefused,          ///< foreign: refused, on record
    kConflictAtStart,  ///< the first effort of two writers under one id at the gate: the cell
                       ///< must not start (the core latches the fault, torque off)
  };
  /// RT. An effort of controller `c` (−1: not the graph's) from `writer` with `writer_key`.
  Admission admit(const msg::Effort& effort, int c, std::uint64_t writer,
                  std::uint64_t writer_key) noexcept;
  /// RT. A writer is gone (unmatched): the ids bound to it answer from a new one again.
  void on_writer_gone(std::uint64_t writer) noexcept { binding_.on_writer_gone(writer); }
  /// RT. The clocked run has begun: a second writer is foreign from now on.
  void start() noexcept { binding_.start(); }
  /// Two writers for one controller id before the run, if any.
  const WriterBinding::Conflict& conflict() const noexcept { return binding_.conflict(); }
  /// The start waits for the writers not heard yet (bounded: kWriterGateS after the first
  /// state); `effort_writers`: matched on the effort topic.
  bool holds_start(int effort_writers, std::int64_t now_ns) const noexcept;

 private:
  void refuse_foreign(const msg::Effort& effort, const char* check, const char* what,
                      std::uint64_t got, std::uint64_t own) noexcept;
  bool refuse_start(const msg::Effort& effort, int c) noexcept;

  const SupervisorConfig* config_;
  const ControllerSet* controllers_;
  const PlantStates* states_;
  EventRaiser* events_;
  RejectionRecorder* records_;
  SupervisorCounts* counts_;
  WriterBinding binding_;
  long long event_window_cycles_;
  long long foreign_event_at_ = -1;  // the seq of the last foreign-writer event
  bool start_refused_ = false;       // the gate's conflict was raised
};

}  // namespace pkm::supervisor
