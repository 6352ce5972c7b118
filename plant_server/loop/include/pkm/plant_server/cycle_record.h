#pragma once
// What plant_server reports of a run: the record of every cycle (--record CSV) and the one-line
// JSON result on stdout that pkmctl and the tests parse.
#include <chrono>
#include <cstdint>
#include <fstream>
#include <memory>
#include <string>

#include "pkm/plant_server/latency_histogram.h"
#include "pkm/types.h"

namespace pkm::plant_server {

/// One CSV row per cycle: what arrived (fresh or held, its latency, its mode), what was
/// commanded, what the drives applied, and the true pose at the cycle's sample. Flushed about
/// every 50 ms (it was every 50 cycles: 200 write(2) a second at 10 kHz), so a killed plant keeps
/// what it recorded but its last 50–60 ms at most.
class CycleRecord {
 public:
  /// Creates `path` with its header, for n actuators and m pose DOF.
  CycleRecord(const std::string& path, int n, int m);

  bool good() const { return out_.good(); }
  /// `latency_ns` and `mode` are −1 when no command arrived for the cycle.
  void add(long long k, bool fresh, std::int64_t latency_ns, int mode, const JointVector& commanded,
           const JointVector& applied, const PoseVector& X);

 private:
  std::unique_ptr<char[]> buffer_;  // the stream's: a flush's rows in one write(2)
  std::ofstream out_;
  std::chrono::steady_clock::time_point flushed_;
};

/// The run's result, as the last line plant_server prints.
struct RunTotals {
  int samples = 0;  ///< scored samples
  double rmse_translation_mm = 0, rmse_rotation_deg = 0, rmse_joint = 0;
  long long missed_commands = 0;
  long long clock_slips = 0;
  double slipped_ms = 0;
  bool fault = false;
  LatencySummary latency;  ///< state → command of the cycles answered in time
};

/// {"samples": …, "rmse_translation_mm": …, …, "fault": …} and a newline; the RMSEs with 17
/// significant digits (lockstep runs are compared with in-process ones digit for digit).
std::string result_line(const RunTotals& r);

}  // namespace pkm::plant_server
