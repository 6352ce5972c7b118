#include "component_host.h"

#include <pthread.h>

#include <cstdio>
#include <exception>

#include "cell_components.h"
#include "plant_component.h"
#include "supervisor_component.h"

namespace pkm::host {

using namespace std::chrono_literals;

const cell::Component& component_of(pkm::config::NodeKind kind) {
  switch (kind) {
    case pkm::config::PLANT_SERVER:
      return plant_server::kPlantServer;
    case pkm::config::SUPERVISOR:
      return supervisor::kSupervisor;
    case pkm::config::CONTROLLER:
      return cell::kController;
    case pkm::config::TRAJECTORY:
      return cell::kTrajectory;
    default:
      return cell::kLogger;
  }
}

struct ComponentHost::Slot {
  cell::NodeLaunch launch;
  std::thread thread;
  runtime::NodeLoop* loop = nullptr;  // once its node exists
  bool started = false, finished = false;
  int code = 1;
};

ComponentHost::ComponentHost(std::vector<cell::NodeLaunch> launches) {
  for (auto& l : launches) {
    slots_.push_back(std::make_unique<Slot>());
    slots_.back()->launch = std::move(l);
  }
}

ComponentHost::~ComponentHost() {
  for (auto& s : slots_)
    if (s->thread.joinable()) {
      if (s->finished)
        s->thread.join();
      else
        s->thread.detach();  // hung: the process ends under it
    }
}

void ComponentHost::run_component(Slot& slot) {
  // The node's name on its thread (and the threads it starts), for top -H, perf and gdb.
  (void)pthread_setname_np(pthread_self(), slot.launch.options.node.substr(0, 15).c_str());
  const auto& component = component_of(slot.launch.graph->node(slot.launch.options.node).kind);
  cell::Node node(slot.launch, component.kind);
  {
    std::lock_guard<std::mutex> l(lock_);
    slot.loop = &node.loop();
    slot.started = true;
    if (stopping_ || shutting_down_) node.loop().request_stop();
  }
  changed_.notify_all();
  int code = 1;
  try {
    code = component.run(node);
  } catch (const std::exception& e) {  // this component stops; the others run on
    node.log().critical("cycle {}: the component failed: {}", node.cycle(), e.what());
    node.set_state(msg::NODE_FAULT, std::string("failed: ") + e.what());
  }
  std::lock_guard<std::mutex> l(lock_);
  slot.loop = nullptr;  // the node (and its loop) ends with this scope
  slot.code = code;
  slot.finished = true;
  changed_.notify_all();
}

int ComponentHost::run(std::chrono::milliseconds grace) {
  for (auto& s : slots_) {
    Slot& slot = *s;
    slot.thread = std::thread([this, &slot] { run_component(slot); });
    std::unique_lock<std::mutex> l(lock_);
    changed_.wait(l, [&] { return slot.started || slot.finished; });
  }
  std::unique_lock<std::mutex> l(lock_);
  auto all_finished = [&] {
    for (const auto& s : slots_)
      if (!s->finished) return false;
    return true;
  };
  changed_.wait(l, [&] { return all_finished() || stopping_ || shutting_down_; });
  if (shutting_down_ && !stopping_) {  // the robot to rest first; they end by themselves
    changed_.wait_for(l, runtime::NodeLoop::kShutdownGrace + 2s,
                      [&] { return stopping_ || !resting_ones_running(); });
    stop_all();
  }
  if (!all_finished()) changed_.wait_for(l, grace, all_finished);
  int code = 0;
  for (const auto& s : slots_) {
    if (!s->finished)
      std::fprintf(stderr, "pkm-process: node '%s' did not stop within %lld ms: left behind\n",
                   s->launch.options.node.c_str(), static_cast<long long>(grace.count()));
    code = std::max(code, s->finished ? s->code : 1);
  }
  return code;
}

bool ComponentHost::resting_ones_running() const {
  for (const auto& s : slots_)
    if (s->loop && s->loop->brings_to_rest()) return true;
  return false;
}

void ComponentHost::stop_all() {
  stopping_ = true;
  for (auto& s : slots_)
    if (s->loop) s->loop->request_stop();
}

void ComponentHost::request_shutdown() {
  {
    std::lock_guard<std::mutex> l(lock_);
    shutting_down_ = true;
    if (!resting_ones_running()) stop_all();
    for (auto& s : slots_)
      if (s->loop && s->loop->brings_to_rest()) s->loop->request_shutdown();
  }
  changed_.notify_all();
}

void ComponentHost::request_stop() {
  {
    std::lock_guard<std::mutex> l(lock_);
    stop_all();
  }
  changed_.notify_all();
}

}  // namespace pkm::host
