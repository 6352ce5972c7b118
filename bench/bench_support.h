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

/// Google Benchmark initialised with `defaults` before the command line (which overrides them);
/// false when an argument is not understood (the library has said which).
inline bool initialize(Arguments& args) {
  benchmark::Initialize(args.argc(), args.argv());
  return !benchmark::ReportUnrecognizedArguments(*args.argc(), args.argv());
}

/// The per-call benches' defaults: medians over 5 repetitions of at least 0.2 s each.
inline const std::vector<std::string> kPerCallDefaults = {"--benchmark_repetitions=5",
                                                          "--benchmark_report_aggregates_only=true",
                                                          "--benchmark_min_time=0.2"};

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

/// The summary table of a per-call timing bench: one block per robot, each row a figure next
/// to the robot's same-run baseline (ratio) and, where judged, its target (PASS/MISS).
class TimeTable {
 public:
  /// Prints the header; `program` names the bench, `column` the label column.
  TimeTable(const MedianCollector& collector, const char* program, const char* column)
      : collector_(collector), out_(collector.summary_stream()) {
    bool any_median = false;
    for (const auto& [name, f] : collector.figures()) any_median |= f.from_median;
    std::fprintf(out_,
                 "\n%s summary: %s wall time per call (CPU time in brackets); x base = ratio to "
                 "baseline/<robot>/inverse_geometry of the same run\n",
                 program, any_median ? "median over repetitions of the" : "single-run");
    std::fprintf(out_, "%-8s %-22s %10s %10s %8s %8s  %s\n", "robot", column, "ns", "(cpu ns)",
                 "x base", "target", "verdict");
  }
  /// Starts a robot's block; `target_ns` ≤ 0: its rows are not judged.
  void robot(const std::string& name, double target_ns) {
    robot_ = name;
    target_ns_ = target_ns;
    base_ = collector_.find("baseline/" + name + "/inverse_geometry");
    row("[baseline IK]", base_, false);
  }
  void row(const std::string& label, const Figure* f, bool judged) {
    if (f == nullptr) return;
    if (f->error) {
      std::fprintf(out_, "%-8s %-22s ERROR: %s\n", robot_.c_str(), label.c_str(),
                   f->error_message.c_str());
      return;
    }
    char ratio[16] = "-", goal[16] = "-";
    if (base_ != nullptr && base_->real_ns > 0)
      std::snprintf(ratio, sizeof ratio, "%.2f", f->real_ns / base_->real_ns);
    const char* verdict = "";
    if (judged && target_ns_ > 0) {
      std::snprintf(goal, sizeof goal, "%.0f", target_ns_);
      const bool ok = f->real_ns <= target_ns_;
      verdict = ok ? "PASS" : "MISS";
      ++(ok ? pass_ : miss_);
    }
    std::fprintf(out_, "%-8s %-22s %10.1f %10.1f %8s %8s  %s\n", robot_.c_str(), label.c_str(),
                 f->real_ns, f->cpu_ns, ratio, goal, verdict);
  }
  void row(const std::string& label, const std::string& figure_name, bool judged) {
    row(label, collector_.find(figure_name), judged);
  }
  /// The closing line: what the targets were and how many rows met them.
  void targets(const char* description) const {
    std::fprintf(out_, "targets: %s: %d PASS, %d MISS\n", description, pass_, miss_);
  }

 private:
  const MedianCollector& collector_;
  std::FILE* out_;
  std::string robot_;
  double target_ns_ = 0;
  const Figure* base_ = nullptr;
  int pass_ = 0, miss_ = 0;
};

}  // namespace pkm::bench
