#include "pkm/plant_server/cycle_record.h"

#include <cstdio>

namespace pkm::plant_server {

CycleRecord::CycleRecord(const std::string& path, int n, int m) : out_(path) {
  out_ << "k,fresh,latency_ns,mode";
  for (const char* col : {"commanded", "applied"})
    for (int i = 0; i < n; ++i) out_ << ',' << col << i;
  for (int i = 0; i < m; ++i) out_ << ",X" << i;
  out_ << '\n';
  out_.precision(17);
}

void CycleRecord::add(long long k, bool fresh, std::int64_t latency_ns, int mode,
                      const JointVector& commanded, const JointVector& applied,
                      const PoseVector& X) {
  out_ << k << ',' << (fresh ? 1 : 0) << ',' << latency_ns << ',' << mode;
  for (int i = 0; i < commanded.size(); ++i) out_ << ',' << commanded[i];
  for (int i = 0; i < applied.size(); ++i) out_ << ',' << applied[i];
  for (int i = 0; i < X.size(); ++i) out_ << ',' << X[i];
  out_ << '\n';
  if (k % 50 == 0) out_.flush();
}

std::string result_line(const RunTotals& r) {
  char line[512];
  std::snprintf(line, sizeof line,
                "{\"samples\": %d, \"rmse_translation_mm\": %.17g, \"rmse_rotation_deg\": %.17g, "
                "\"rmse_joint\": %.17g, \"missed_commands\": %lld, \"clock_slips\": %lld, "
                "\"slipped_ms\": %.3f, \"fault\": %s}\n",
                r.samples, r.rmse_translation_mm, r.rmse_rotation_deg, r.rmse_joint,
                r.missed_commands, r.clock_slips, r.slipped_ms, r.fault ? "true" : "false");
  return line;
}

}  // namespace pkm::plant_server
