#pragma once
// The faults a controller node injects into its own answers (graph: node.inject), to prove the
// supervisor in tests and commissioning. Pure: it alters an Effort (or says the measurement is
// to be corrupted) for the cycles of its window and nothing else; no DDS, no I/O, no allocation.
#include <cstdint>

#include <pkm/msg/pkm_msgs.h>

#include "pkm/config/graph.pb.h"
#include "pkm/robots/parallel_robot.h"
#include "pkm/types.h"

namespace pkm::cell {

class FaultInjector {
 public:
  /// `fault` as the graph gives it (kind NONE: never injects). `model` is the controller's.
  FaultInjector(const pkm::config::FaultInjection& fault, const robots::ParallelRobot& model);

  /// RT. Cycle k is one of the window's: at_cycle, at_cycle + every, … (`cycles` of them).
  bool applies_at(long long k) const noexcept;
  /// RT. The law must be stepped on a corrupted measurement (q ← NaN) at cycle k.
  bool corrupts_state(long long k) const noexcept;
  /// RT. The process must die (SIGKILL, as kill -9) on state k, without answering it.
  bool crashes_at(long long k) const noexcept;
  /// RT. The controller's cycle must throw on state k (THROW).
  bool throws_at(long long k) const noexcept;
  /// How long (s) the process stalls before answering state k (STALL at at_cycle; else 0).
  double stall_s_at(long long k) const noexcept;
  /// RT. Alters `e`, the answer to state k, as the fault says; false if nothing was altered.
  /// `measured`: the kinematics at the measured joints (INTERNAL_FORCE's projector).
  bool alter(long long k, const robots::Kinematics& measured, msg::Effort& e) noexcept;

  pkm::config::FaultInjection::Kind kind() const { return fault_.kind(); }

 private:
  pkm::config::FaultInjection fault_;
  const robots::ParallelRobot& model_;
  JointVector limits_;
  JointMatrix projector_;
};

}  // namespace pkm::cell
