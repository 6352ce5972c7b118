#pragma once
// Several nodes of a graph in one process (graph `process` sections): each a component
// (nodes/cell/component.h) in its own thread, with its own DDS participant, its role's realtime
// priority and its own CPU. The host owns what is the process's: the shutdown signals, the order
// the components start in, and the exit code. A component that throws stops alone (its node
// reports a fault and leaves the DDS graph); one that hangs is left behind at the end.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "component.h"

namespace pkm::host {

/// The component of each node kind.
const cell::Component& component_of(pkm::config::NodeKind kind);

class ComponentHost {
 public:
  /// `launches`: one per node, in the order they start (each starts once the previous one made
  /// its DDS participant: the first one's threads are the process's DDS threads under Cyclone).
  explicit ComponentHost(std::vector<cell::NodeLaunch> launches);
  ~ComponentHost();
  ComponentHost(const ComponentHost&) = delete;
  ComponentHost& operator=(const ComponentHost&) = delete;

  /// Runs every component until all returned, or, after a stop request, until `grace` passed
  /// (a hung one is left behind). The process's exit code: the highest of its components'
  /// (1 for one that threw or was left behind).
  int run(std::chrono::milliseconds grace);
  /// Thread-safe (SIGINT/SIGTERM): the components that bring the robot to rest first (the plant,
  /// the supervisor, once running) are asked to, and every other one stops once they have ended
  /// — a composed logger records the stop; with none of them here, every component stops now.
  void request_shutdown();
  /// Thread-safe (a second signal): every component stops now.
  void request_stop();

 private:
  struct Slot;
  void run_component(Slot& slot);
  bool resting_ones_running() const;  // under lock_
  void stop_all();                    // under lock_
  std::vector<std::unique_ptr<Slot>> slots_;
  std::mutex lock_;  // slots' loops and finishing; never taken by a component's cycle
  std::condition_variable changed_;
  bool stopping_ = false, shutting_down_ = false;
};

}  // namespace pkm::host
