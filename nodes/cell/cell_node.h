#pragma once
// What every process of the cell shares: one way to parse its command line, load the scenario,
// start DDS and log. A process is a thin shell around sim::PlantSide / ControllerSide.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <pkm/msg/pkm_msgs.h>

#include <spdlog/spdlog.h>

#include "pkm/robots/catalogue.h"
#include "pkm/runtime/node_loop.h"
#include "pkm/scenarios/scenario.h"

namespace pkm::cell {

struct NodeOptions {
  std::string node;              ///< node name (logs, events)
  std::string scenario;          ///< scenario file (robot, plant, trajectory, controllers)
  int domain = 0;                ///< DDS domain
  std::string prefix = "cell/";  ///< topic prefix, e.g. "cell1/delta/"
  int controller = 0;            ///< controller index in the scenario (controller node)
  std::string controller_id = "c0";
  std::string mode = "lockstep";  ///< lockstep | realtime
  std::string record;             ///< plant: CSV of every applied effort; logger: the MCAP file
  int hold_cycles = 10;   ///< plant, realtime: cycles a missing command is held, then torque off
  int state_readers = 2;  ///< plant: readers of the state to wait for before cycle 0
};

/// Parses the common options; --help prints `usage` and exits 0, a bad option exits 2 naming it.
NodeOptions parse_options(int argc, char** argv, const char* node, const char* usage);

/// The logger of this node: every line says which node (cycle numbers go in the messages).
std::shared_ptr<spdlog::logger> make_logger(const std::string& node);

/// 64-bit FNV-1a of the robot and prefix: a node of another robot is detected, not obeyed.
std::uint64_t robot_id(const std::string& robot, const std::string& prefix);

/// Nanoseconds on the monotonic clock (the hop timestamps).
std::int64_t now_ns();

/// The period the QoS deadlines are derived from: the control period in realtime mode; in
/// lockstep (as fast as the graph goes, no clock) only a stall of seconds is a missed deadline.
double qos_period(const NodeOptions& o, double dt);

/// The setpoints of a run by index, as they arrive from the trajectory node (preallocated).
class SetpointBuffer {
 public:
  explicit SetpointBuffer(int samples) : samples_(samples), have_(samples, false) {}
  /// Takes every waiting setpoint from `reader` (an untaken one keeps the wait-set triggered).
  void take_all(runtime::Reader<msg::Setpoint>& reader);
  bool has(long long k) const { return k >= 0 && k < samples_ && have_[k]; }
  const trajectory::CartesianSample& at(long long k) const { return samples_at_[k]; }

 private:
  int samples_;
  std::vector<bool> have_;
  std::vector<trajectory::CartesianSample> samples_at_ =
      std::vector<trajectory::CartesianSample>(samples_);
};

/// Number of samples of the scenario's run: duration × rate + 1.
int sample_count(const scenarios::Scenario& s);

}  // namespace pkm::cell
