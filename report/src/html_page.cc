// The report page: one HTML file, its figures embedded (data: URIs, base64 by OpenSSL), no
// script or style from anywhere else.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <openssl/evp.h>

#include "pkm/report/report.h"

namespace pkm::report {
namespace {

std::string escaped(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string base64_of(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string out(4 * ((bytes.size() + 2) / 3) + 1, '\0');
  const int n = EVP_EncodeBlock(reinterpret_cast<unsigned char*>(out.data()),
                                reinterpret_cast<const unsigned char*>(bytes.data()),
                                static_cast<int>(bytes.size()));
  out.resize(static_cast<std::size_t>(n));
  return out;
}

std::string fixed(double v, int digits) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

// The thesis's criteria as the plant computed them ([5.7]–[5.9]), one row per run.
void criteria_table(std::ostream& h, const std::vector<RunData>& runs) {
  h << "<h2>Criteria</h2>\n<table id=\"criteria\"><tr><th>run</th><th>RMSE<sub>T</sub> (mm)</th>"
       "<th>RMSE<sub>R</sub> (deg)</th><th>RMSE<sub>J</sub></th><th>cycles scored</th>"
       "<th>missed commands</th><th>state→command median / p99 (µs)</th><th>fault</th></tr>\n";
  for (const auto& r : runs) {
    h << "<tr><td>" << escaped(r.label) << "</td>";
    if (!r.result) {
      h << "<td colspan=\"7\">no result recorded (the run did not end)</td></tr>\n";
      continue;
    }
    const auto& p = *r.result;
    char rmse[3][40];
    std::snprintf(rmse[0], sizeof rmse[0], "%.17g", p.rmse_translation_mm);
    std::snprintf(rmse[1], sizeof rmse[1], "%.17g", p.rmse_rotation_deg);
    std::snprintf(rmse[2], sizeof rmse[2], "%.17g", p.rmse_joint);
    h << "<td class=\"rmse_t\">" << rmse[0] << "</td><td class=\"rmse_r\">" << rmse[1]
      << "</td><td class=\"rmse_j\">" << rmse[2] << "</td><td>" << p.samples << "</td><td>"
      << p.missed_commands << "</td><td>" << fixed(p.latency_median_us, 0) << " / "
      << fixed(p.latency_p99_us, 0) << "</td><td>" << (p.fault ? "yes" : "no") << "</td></tr>\n";
  }
  h << "</table>\n";
}

void events_table(std::ostream& h, const RunData& r) {
  h << "<h2>Events of " << escaped(r.label) << "</h2>\n";
  if (r.marks.empty()) {
    h << "<p>No stop, trip, reset, swap or failover.</p>\n";
    return;
  }
  h << "<table class=\"events\"><tr><th>t (s)</th><th>what</th><th>node</th><th>reason</th>"
       "<th>text</th></tr>\n";
  for (const auto& m : r.marks)
    h << "<tr class=\"" << m.kind << "\"><td>" << fixed(m.t, 3) << "</td><td>"
      << (m.kind == "stop" ? "stop, category " + std::to_string(m.stop_category) : m.kind)
      << "</td><td>" << escaped(m.node) << "</td><td>" << escaped(m.reason) << "</td><td>"
      << escaped(m.text) << "</td></tr>\n";
  h << "</table>\n";
}

void run_table(std::ostream& h, const RunData& r) {
  h << "<h2>Run " << escaped(r.label) << "</h2>\n<table class=\"run\">";
  auto row = [&](const std::string& k, const std::string& v) {
    h << "<tr><th>" << k << "</th><td>" << escaped(v) << "</td></tr>";
  };
  row("recording", r.source.string());
  if (r.meta) {
    row("robot", r.meta->robot + (r.meta->redundant ? " (redundantly actuated)" : ""));
    row("graph", r.meta->graph_name + " (" + r.meta->graph_file + ")");
    row("mode", r.meta->mode + ", " + fixed(r.meta->rate_hz, 0) + " Hz");
    row("host", r.meta->host);
    row("pkm-cell", r.meta->version);
  }
  row("cycles recorded",
      std::to_string(r.t.size()) +
          (r.t.empty() ? ""
                       : ", " + fixed(r.t.front(), 3) + " s to " + fixed(r.t.back(), 3) + " s"));
  h << "</table>\n";
  for (const auto& n : r.notes) h << "<p class=\"note\">Not drawn: " << escaped(n) << ".</p>\n";
  if (r.meta && !r.meta->graph_text.empty())
    h << "<details><summary>The graph as loaded</summary><pre>" << escaped(r.meta->graph_text)
      << "</pre></details>\n";
}

// Says, once the page has loaded, how many figures the browser decoded and how many requests
// failed (a listener in the head, before anything loads): what a test reads.
constexpr const char* kFigureCheck = R"(<script>
let failedRequests = 0;
window.addEventListener('error', (e) => { if (e.target !== window) ++failedRequests; }, true);
window.addEventListener('load', () => {
  const figures = [...document.querySelectorAll('img.figure')];
  const drawn = figures.filter((i) => i.complete && i.naturalWidth > 0).length;
  document.getElementById('figure-check').textContent =
    'figures drawn: ' + drawn + ' of ' + figures.length + '; failed requests: ' + failedRequests;
});
</script>
)";

}  // namespace

void write_page(const std::vector<RunData>& runs, const std::vector<Figure>& figures,
                const std::filesystem::path& html) {
  std::ostringstream h;
  std::string title = "pkm-cell report: ";
  for (std::size_t i = 0; i < runs.size(); ++i) title += (i ? " vs " : "") + runs[i].label;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << escaped(title)
    << "</title>\n<style>body{font-family:sans-serif;margin:2em;max-width:1200px}"
       "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 8px;"
       "text-align:left}tr.stop td{background:#fde0e0}tr.failover td,tr.swap td{background:#e8f0fe}"
       "img.figure{max-width:100%;border:1px solid #eee}.note{color:#a33}#figure-check{color:#888}"
       "</style>\n"
    << kFigureCheck << "</head><body>\n<h1>" << escaped(title) << "</h1>\n";
  criteria_table(h, runs);
  for (const auto& f : figures)
    h << "<h2 id=\"" << f.id << "\">" << escaped(f.title) << "</h2>\n<p>" << escaped(f.caption)
      << " Vertical lines: " << escaped(runs.front().label)
      << "'s events.</p>\n<img class=\"figure\" alt=\"" << escaped(f.title)
      << "\" src=\"data:image/png;base64," << base64_of(f.png) << "\">\n";
  for (const auto& r : runs) {
    events_table(h, r);
    run_table(h, r);
  }
  h << "<p id=\"figure-check\"></p>\n</body></html>\n";
  std::ofstream(html) << h.str();
}

std::filesystem::path write_report(const std::vector<RunData>& runs,
                                   const std::filesystem::path& out) {
  std::filesystem::create_directories(out);
  const auto figures = draw_figures(runs, out / "figures");
  const auto page = out / "index.html";
  write_page(runs, figures, page);
  return page;
}

}  // namespace pkm::report
