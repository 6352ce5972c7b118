#pragma once
// One figure as gnuplot draws it: what plots.cc chooses and figures.cc writes.
#include <filesystem>
#include <string>
#include <vector>

#include "pkm/report/run_data.h"

namespace pkm::report {

struct Plot {
  std::string id, title, caption, ylabel, y2label;
  std::vector<std::string> series;  // gnuplot plot clauses
};

/// The figures of `runs` (their data files run<r>*.dat in `dir`).
std::vector<Plot> plots_of(const std::vector<RunData>& runs, const std::filesystem::path& dir);

}  // namespace pkm::report
