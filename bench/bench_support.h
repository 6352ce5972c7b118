#pragma once
// Shared by the bench/ programs: default command-line arguments and a reporter that forwards to
// the library's own display reporter (so --benchmark_format and --benchmark_color still work)
// while keeping each benchmark's median for a summary printed after the run.
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

namespace pkm::bench {

/// argv with `defaults` inserted right after the program name. Google Benchmark parses flags in
/// order and the last assignment wins, so anything the user passes overrides a default.
class Arguments {
 public:
  Arguments(int argc, char** argv, const std::vector<std::string>& defaults) {
    storage_.emplace_back(argv[0]);
    for (const auto& d : defaults) storage_.push_back(d);
    for (int i = 1; i < argc; ++i) storage_.emplace_back(argv[i]);
    for (auto& s : storage_) pointers_.push_back(s.data());
    pointers_.push_back(nullptr);
    argc_ = static_cast<int>(storage_.size());
  }
  int* argc() { return &argc_; }
  char** argv() { return pointers_.data(); }

 private:
  std::vector<std::string> storage_;
  std::vector<char*> pointers_;
  int argc_ = 0;
};

/// One benchmark's figure for the summary: the median over repetitions when the run has them,
/// else the single run's value.
struct Figure {
  double real_ns = 0.0;                    ///< wall-clock time per iteration (ns)
  double cpu_ns = 0.0;                     ///< CPU time per iteration (ns)
  std::map<std::string, double> counters;  ///< user counters (items_per_second …)
  bool from_median = false;
  bool error = false;
  std::string error_message;
};

class MedianCollector : public benchmark::BenchmarkReporter {
 public:
  /// Output of the summary: stdout under the console format, stderr otherwise (so that
  /// --benchmark_format=json on stdout stays parseable).
  MedianCollector() : inner_(benchmark::CreateDefaultDisplayReporter()) {}

  bool ReportContext(const Context& context) override { return inner_->ReportContext(context); }
  void ReportRuns(const std::vector<Run>& runs) override {
    inner_->ReportRuns(runs);
    for (const auto& r : runs) {
      const std::string name = r.run_name.str();
      Figure& f = figures_[name];
      if (r.error_occurred) {
        f.error = true;
        f.error_message = r.error_message;
        continue;
      }
      const bool median = r.run_type == Run::RT_Aggregate && r.aggregate_name == "median";
      const bool single = r.run_type == Run::RT_Iteration && !f.from_median;
      if (!median && !single) continue;
      const double to_ns = 1e9 / benchmark::GetTimeUnitMultiplier(r.time_unit);
      f.real_ns = r.GetAdjustedRealTime() * to_ns;
      f.cpu_ns = r.GetAdjustedCPUTime() * to_ns;
      f.counters.clear();
      for (const auto& [key, counter] : r.counters) f.counters[key] = counter.value;
      f.from_median = median;
    }
  }
  void Finalize() override { inner_->Finalize(); }

  const std::map<std::string, Figure>& figures() const { return figures_; }
  const Figure* find(const std::string& name) const {
    const auto it = figures_.find(name);
    return it == figures_.end() || it->second.error ? nullptr : &it->second;
  }
  std::FILE* summary_stream() const {
    return dynamic_cast<benchmark::ConsoleReporter*>(inner_) != nullptr ? stdout : stderr;
  }

 private:
  benchmark::BenchmarkReporter* inner_;  // owned by the library (a function-local static)
  std::map<std::string, Figure> figures_;
};

}  // namespace pkm::bench
