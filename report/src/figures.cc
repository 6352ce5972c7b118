// The figures, drawn by gnuplot (pngcairo): one data file per run, one script for all.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "pkm/report/report.h"
#include "plot.h"

namespace pkm::report {
namespace {

std::string number(double v) {
  if (!std::isfinite(v)) return "NaN";
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

// Joint error scale and unit per actuator: rotary in deg, linear in mm ([5.9]).
std::pair<double, std::string> joint_unit(const RunData& r, int i) {
  const bool linear = r.meta && i < static_cast<int>(r.meta->actuator_kinds.size()) &&
                      r.meta->actuator_kinds[static_cast<std::size_t>(i)] == "linear";
  return linear ? std::pair{1e3, std::string("mm")} : std::pair{180.0 / M_PI, std::string("deg")};
}

// Columns: 1 t | 2-5 e(x,y,z mm; α deg) | 6 |e| mm | 7-10 xd | 11-14 x (mm, deg) |
// then per actuator i (n of them): joint error, tau, tau_min, tau_max | held (cumulative) |
// redundant robots: ‖(I − R)τ‖, its bound.
void write_cycles(const RunData& r, const std::filesystem::path& file) {
  std::ofstream out(file);
  const int n = r.actuators;
  long long held = 0;
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    out << number(r.t[k]);
    double norm2 = 0;
    std::array<double, 4> e{};
    for (int a = 0; a < 4; ++a) {
      const double scale = a == 3 ? 180.0 / M_PI : 1e3;
      e[a] = (r.xd[k][a] - r.x[k][a]) * scale;
      if (a < 3 && std::isfinite(e[a])) norm2 += e[a] * e[a];
    }
    for (double v : e) out << ' ' << number(v);
    out << ' ' << number(std::isfinite(e[0]) ? std::sqrt(norm2) : NAN);
    for (int a = 0; a < 4; ++a) out << ' ' << number(r.xd[k][a] * (a == 3 ? 180.0 / M_PI : 1e3));
    for (int a = 0; a < 4; ++a) out << ' ' << number(r.x[k][a] * (a == 3 ? 180.0 / M_PI : 1e3));
    for (int i = 0; i < n; ++i) {
      const auto u = static_cast<std::size_t>(i);
      const double qd = u < r.qd[k].size() ? r.qd[k][u] : NAN;
      const double q = u < r.q[k].size() ? r.q[k][u] : NAN;
      out << ' ' << number((qd - q) * joint_unit(r, i).first);
      for (const auto* column : {&r.tau, &r.tau_min, &r.tau_max})
        out << ' ' << number(u < (*column)[k].size() ? (*column)[k][u] : NAN);
    }
    held += r.held[k];
    out << ' ' << held;
    if (!r.internal_force.empty())
      out << ' ' << number(r.internal_force[k]) << ' '
          << number(r.internal_force_bound > 0 ? r.internal_force_bound : NAN);
    out << '\n';
  }
}

void write_estimates(const RunData& r, const std::filesystem::path& file) {
  std::ofstream out(file);
  for (std::size_t k = 0; k < r.estimate_t.size(); ++k) {
    out << number(r.estimate_t[k]);
    for (double v : r.estimates[k]) out << ' ' << number(v);
    out << '\n';
  }
}

void write_misses(const RunData& r, const std::filesystem::path& file) {
  std::ofstream out(file);
  for (const auto& [node, points] : r.deadline_misses) {
    out << "# " << node << '\n';
    for (const auto& [t, n] : points) out << number(t) << ' ' << number(n) << '\n';
    out << "\n\n";  // a gnuplot index per node
  }
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\\\"") : std::string(1, c);
  return out + "\"";
}

// The events of the (first) run as vertical lines, labelled, on every plot.
std::string marks(const RunData& r) {
  std::ostringstream g;
  int tag = 1;
  for (const auto& m : r.marks) {
    const char* colour = m.kind == "stop"       ? "#d62728"
                         : m.kind == "failover" ? "#ff7f0e"
                         : m.kind == "swap"     ? "#1f77b4"
                         : m.kind == "trip"     ? "#999999"
                                                : "#2ca02c";
    g << "set arrow " << tag << " from " << number(m.t) << ", graph 0 to " << number(m.t)
      << ", graph 1 nohead lc rgb '" << colour << "' lw 1.5 dt 2 front\n"
      << "set label " << tag << ' '
      << quoted(m.kind == "stop" ? "stop " + std::to_string(m.stop_category) + " " + m.reason
                                 : m.kind + (m.kind == "trip" ? " " + m.reason : ""))
      << " at " << number(m.t) << ", graph 0.98 rotate by 90 right offset 1,0 font ',8' tc rgb '"
      << colour << "' front\n";
    ++tag;
  }
  return g.str();
}

std::string script_of(const Plot& p, const RunData& first, const std::filesystem::path& png) {
  std::ostringstream g;
  g << "reset\nset terminal pngcairo noenhanced size 1100,440 font 'sans,10'\nset output "
    << quoted(png.string()) << "\nset datafile missing 'NaN'\nset grid\nset key outside right\n"
    << "set autoscale xfix\nset offsets 0, 0, graph 0.05, graph 0.05\n"
    << "set xlabel 'time (s)'\nset ylabel " << quoted(p.ylabel) << "\nset title " << quoted(p.title)
    << '\n';
  if (!p.y2label.empty()) g << "set y2label " << quoted(p.y2label) << "\nset y2tics\n";
  g << marks(first) << "plot ";
  for (std::size_t i = 0; i < p.series.size(); ++i) g << (i ? ", \\\n     " : "") << p.series[i];
  g << "\nunset output\n";
  return g.str();
}

}  // namespace

std::vector<Figure> draw_figures(const std::vector<RunData>& runs,
                                 const std::filesystem::path& where) {
  if (runs.empty()) throw std::invalid_argument("draw_figures: no run");
  const auto dir = std::filesystem::absolute(where);
  std::filesystem::create_directories(dir);
  for (std::size_t r = 0; r < runs.size(); ++r) {
    write_cycles(runs[r], dir / ("run" + std::to_string(r) + ".dat"));
    write_estimates(runs[r], dir / ("run" + std::to_string(r) + "_estimates.dat"));
    write_misses(runs[r], dir / ("run" + std::to_string(r) + "_misses.dat"));
  }
  std::vector<Figure> figures;
  std::ofstream script(dir / "figures.gp");
  for (const auto& p : plots_of(runs, dir)) {
    if (p.series.empty()) continue;
    const auto png = dir / (p.id + ".png");
    script << script_of(p, runs.front(), png);
    figures.push_back({p.id, p.title, p.caption, png});
  }
  script.close();
  const std::string log = (dir / "gnuplot.log").string();
  const int status = std::system(
      ("cd " + quoted(dir.string()) + " && gnuplot figures.gp > " + quoted(log) + " 2>&1").c_str());
  if (status != 0) {
    std::ifstream in(log);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127)
      throw std::runtime_error("gnuplot not found (apt install gnuplot-nox): " + text);
    throw std::runtime_error("gnuplot failed on " + (dir / "figures.gp").string() + ": " + text);
  }
  return figures;
}

}  // namespace pkm::report
