#include "pkm/plant_server/cycle_record.h"

#include <array>
#include <charconv>
#include <cstdio>

namespace pkm::plant_server {

namespace {
constexpr std::size_t kBufferBytes = 256 * 1024;  // 50 ms at 10 kHz: ≈ 500 rows of ≈ 300 B
constexpr std::chrono::milliseconds kFlushPeriod{50};
}  // namespace

CycleRecord::CycleRecord(const std::string& path, int n, int m)
    : buffer_(std::make_unique<char[]>(kBufferBytes)) {
  out_.rdbuf()->pubsetbuf(buffer_.get(), kBufferBytes);  // before open, or libstdc++ ignores it
  out_.open(path);
  flushed_ = std::chrono::steady_clock::now();
  out_ << "k,fresh,latency_ns,mode";
  for (const char* col : {"commanded", "applied"})
    for (int i = 0; i < n; ++i) out_ << ',' << col << i;
  for (int i = 0; i < m; ++i) out_ << ",X" << i;
  out_ << '\n';
}

namespace {
// One field of a row: ',' and `x` in the shortest form that reads back to the same double
// (std::to_chars) — on the drive loop's thread every cycle, where printf's %.17g (what an
// ostream at precision 17 does) was a few µs of a 10 kHz cycle (perf: printf_fp, hack_digit).
template <class T>
char* field(char* at, char* end, T x) {
  *at++ = ',';
  return std::to_chars(at, end, x).ptr;
}
}  // namespace

void CycleRecord::add(long long k, bool fresh, std::int64_t latency_ns, int mode,
                      const JointVector& commanded, const JointVector& applied,
                      const PoseVector& X) {
  // At most 4 + 2·kMaxActuators + kMaxDof fields of at most 25 characters: no allocation.
  std::array<char, 1024> row;
  char* const end = row.data() + row.size() - 1;
  char* at = std::to_chars(row.data(), end, k).ptr;
  at = field(at, end, fresh ? 1 : 0);
  at = field(at, end, latency_ns);
  at = field(at, end, mode);
  for (int i = 0; i < commanded.size(); ++i) at = field(at, end, commanded[i]);
  for (int i = 0; i < applied.size(); ++i) at = field(at, end, applied[i]);
  for (int i = 0; i < X.size(); ++i) at = field(at, end, X[i]);
  *at++ = '\n';
  out_.write(row.data(), at - row.data());
  if (k % 10 != 0) return;  // the clock read every 10th cycle only
  if (const auto now = std::chrono::steady_clock::now(); now - flushed_ >= kFlushPeriod)
    out_.flush(), flushed_ = now;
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
