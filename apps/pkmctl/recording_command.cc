// pkmctl recover: the summary and indexes for a recording whose logger was killed; pkmctl report:
// a run's page of figures from its recording alone.
#include <cstdio>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "pkm/recording/mcap.h"
#include "pkm/report/report.h"

namespace pkmctl {

namespace {

// FILE… [--out PATH] [--json], as recover and report take them; nullopt (said why) on a usage
// error.
struct FilesOut {
  std::vector<std::string> files;
  std::string out;
  bool json = false;
};

std::optional<FilesOut> parse_files_out(const char* command,
                                        const std::vector<std::string_view>& args,
                                        std::size_t max_files, const char* expected) {
  FilesOut o;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--json") {
      o.json = true;
    } else if (args[i] == "--out" && i + 1 < args.size()) {
      o.out = std::string(args[++i]);
    } else if (!args[i].starts_with("--") && o.files.size() < max_files) {
      o.files.emplace_back(args[i]);
    } else {
      std::fprintf(stderr, "pkmctl %s: unexpected '%s' (see --help)\n", command,
                   std::string(args[i]).c_str());
      return std::nullopt;
    }
  }
  if (o.files.empty()) {
    std::fprintf(stderr, "pkmctl %s: expected %s (see --help)\n", command, expected);
    return std::nullopt;
  }
  return o;
}

}  // namespace

int recover_command(const std::vector<std::string_view>& args) {
  const auto o = parse_files_out("recover", args, 1, "a recording FILE.mcap");
  if (!o) return 2;
  const std::string in = o->files.front();
  std::string out = o->out;
  const bool json = o->json;
  if (out.empty()) out = in;
  const auto r = pkm::recording::recover(in, out);  // throws: pkmctl prints why, exit 1
  const auto check = pkm::recording::check_index(out);
  if (json) {
    std::printf("%s\n", nlohmann::json{{"file", out},
                                       {"was_complete", r.was_complete},
                                       {"messages", r.messages},
                                       {"chunks", r.chunks},
                                       {"dropped_bytes", r.dropped_bytes},
                                       {"indexed", check.ok},
                                       {"error", check.error}}
                            .dump()
                            .c_str());
  } else if (r.was_complete) {
    std::printf("%s: already complete and indexed (%llu messages)%s\n", out.c_str(),
                static_cast<unsigned long long>(r.messages), out == in ? "" : ": copied");
  } else {
    std::printf(
        "%s: %llu messages in %llu chunks, indexed; %llu bytes of a record cut off "
        "dropped\n",
        out.c_str(), static_cast<unsigned long long>(r.messages),
        static_cast<unsigned long long>(r.chunks),
        static_cast<unsigned long long>(r.dropped_bytes));
  }
  if (!check.ok) std::fprintf(stderr, "pkmctl recover: %s: %s\n", out.c_str(), check.error.c_str());
  return check.ok ? 0 : 1;
}

// Where a report goes by default: beside the (first) run, named after what it compares.
std::filesystem::path default_report_dir(const std::vector<pkm::report::RunData>& runs) {
  const auto& first = runs.front().source;
  std::string name = "report";
  for (std::size_t i = 1; i < runs.size(); ++i) name += "_vs_" + runs[i].label;
  return first.parent_path() / (first.stem() == "run" ? name : first.stem().string() + "_" + name);
}

int report_command(const std::vector<std::string_view>& args) {
  const auto o = parse_files_out("report", args, 16, "a run folder or a recording");
  if (!o) return 2;
  std::filesystem::path out = o->out;
  const bool json = o->json;
  std::vector<std::filesystem::path> inputs(o->files.begin(), o->files.end());
  std::vector<pkm::report::RunData> runs;
  for (const auto& in : inputs) runs.push_back(pkm::report::load_run(in));
  if (out.empty()) out = default_report_dir(runs);
  const auto page = pkm::report::write_report(runs, out);
  if (json) {
    nlohmann::json j{{"report", page.string()}, {"runs", nlohmann::json::array()}};
    for (const auto& r : runs) {
      nlohmann::json run{{"label", r.label},
                         {"source", r.source.string()},
                         {"cycles", r.t.size()},
                         {"events", r.marks.size()},
                         {"notes", r.notes}};
      if (r.result) run["rmse_translation_mm"] = r.result->rmse_translation_mm;
      j["runs"].push_back(run);
    }
    std::printf("%s\n", j.dump().c_str());
  } else {
    for (const auto& r : runs)
      for (const auto& n : r.notes) std::printf("%s: not drawn: %s\n", r.label.c_str(), n.c_str());
    std::printf("report: %s\n", page.string().c_str());
  }
  return 0;
}

}  // namespace pkmctl
