#pragma once
// The report of one run, or several overlaid (baseline and proposed, realtime and lockstep): the
// figures drawn by gnuplot from the runs' recordings, and one self-contained HTML page (figures
// embedded) with the thesis's criteria, the events, the graph and the versions.
#include <filesystem>
#include <string>
#include <vector>

#include "pkm/report/run_data.h"

namespace pkm::report {

struct Figure {
  std::string id, title, caption;
  std::filesystem::path png;
};

/// Draws the figures of `runs` as PNG files in `dir` with gnuplot (its script and data files
/// stay beside them); throws std::runtime_error with gnuplot's own message when it is missing or
/// fails.
std::vector<Figure> draw_figures(const std::vector<RunData>& runs,
                                 const std::filesystem::path& dir);

/// The page: figures embedded as data: URIs, so the one file opens anywhere.
void write_page(const std::vector<RunData>& runs, const std::vector<Figure>& figures,
                const std::filesystem::path& html);

/// Both: `out`/index.html (and its figures in `out`); returns the page's path.
std::filesystem::path write_report(const std::vector<RunData>& runs,
                                   const std::filesystem::path& out);

}  // namespace pkm::report
