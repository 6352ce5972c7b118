#include "cell_node.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <spdlog/sinks/stdout_color_sinks.h>

namespace pkm::cell {

NodeOptions parse_options(int argc, char** argv, const char* node, const char* usage) {
  NodeOptions o;
  o.node = node;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf("usage: %s --scenario FILE [--domain D] [--prefix P] [--node NAME] %s\n", node,
                  usage);
      std::exit(0);
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "%s: option %s needs a value (see --help)\n", node, a.c_str());
      std::exit(2);
    }
    const std::string v = argv[++i];
    if (a == "--scenario")
      o.scenario = v;
    else if (a == "--domain")
      o.domain = std::atoi(v.c_str());
    else if (a == "--prefix")
      o.prefix = v;
    else if (a == "--node")
      o.node = v;
    else if (a == "--controller")
      o.controller = std::atoi(v.c_str());
    else if (a == "--id")
      o.controller_id = v;
    else if (a == "--mode")
      o.mode = v;
    else if (a == "--record")
      o.record = v;
    else if (a == "--state-readers")
      o.state_readers = std::atoi(v.c_str());
    else if (a == "--hold-cycles")
      o.hold_cycles = std::atoi(v.c_str());
    else {
      std::fprintf(stderr, "%s: unknown option %s (see --help)\n", node, a.c_str());
      std::exit(2);
    }
  }
  if (o.scenario.empty()) {
    std::fprintf(stderr, "%s: --scenario FILE is required (see --help)\n", node);
    std::exit(2);
  }
  if (o.mode != "lockstep" && o.mode != "realtime") {
    std::fprintf(stderr, "%s: --mode must be lockstep or realtime, not '%s'\n", node,
                 o.mode.c_str());
    std::exit(2);
  }
  return o;
}

std::shared_ptr<spdlog::logger> make_logger(const std::string& node) {
  auto logger = spdlog::stderr_color_mt(node);
  logger->set_pattern("[%H:%M:%S.%e] [%n] [%l] %v");
  return logger;
}

std::uint64_t robot_id(const std::string& robot, const std::string& prefix) {
  std::uint64_t h = 1469598103934665603ull;
  for (char c : prefix + robot) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  return h;
}

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

double qos_period(const NodeOptions& o, double dt) {
  return o.mode == "lockstep" ? 1.0 : dt;
}

void SetpointBuffer::take_all(runtime::Reader<msg::Setpoint>& reader) {
  msg::Setpoint sp;
  while (reader.take(sp)) {
    if (sp.index() >= static_cast<std::uint64_t>(samples_)) continue;
    auto& c = samples_at_[sp.index()];
    c.time_s = sp.time_s();
    for (int a = 0; a < 4; ++a) {  // the trajectory's own offsets (x, y, z, α)
      c.position[a] = sp.xd()[a];
      c.velocity[a] = sp.xd_dot()[a];
      c.acceleration[a] = sp.xd_ddot()[a];
    }
    have_[sp.index()] = true;
  }
}

int sample_count(const scenarios::Scenario& s) {
  const auto trajectory = s.make_trajectory();
  return static_cast<int>(std::floor(trajectory->duration_s() * s.rate_hz() + 1e-9)) + 1;
}

}  // namespace pkm::cell
