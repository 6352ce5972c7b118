// Which figures a report has and what each plots: for one run every axis and actuator, for
// several runs overlaid the same quantities, one dash pattern per run.
#include <cmath>
#include <string>
#include <vector>

#include "pkm/report/report.h"
#include "plot.h"

namespace pkm::report {

namespace {

const char* kAxes[] = {"x", "y", "z", "α"};
const char* kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"};

struct Source {
  std::string file, label;  // gnuplot-quoted data file, the run's label ("" for one run)
  int dash;
  const RunData* run;
};

std::string clause(const Source& s, const std::string& using_, const std::string& title, int colour,
                   double width = 1.2, int dash = 0) {
  return "'" + s.file + "' using " + using_ + " with lines lw " + std::to_string(width) + " dt " +
         std::to_string(dash ? dash : s.dash) + " lc rgb '" + kColours[colour % 6] + "' title '" +
         (s.label.empty() ? "" : s.label + ": ") + title + "'";
}

bool has_axis(const RunData& r, int a) {
  for (std::size_t k = 0; k < r.x.size(); ++k)
    if (std::isfinite(r.x[k][static_cast<std::size_t>(a)]) &&
        std::isfinite(r.xd[k][static_cast<std::size_t>(a)]))
      return true;
  return false;
}

std::string effort_unit(const RunData& r) {
  if (!r.meta || r.meta->actuator_kinds.empty()) return "N·m or N";
  bool rotary = false, linear = false;
  for (const auto& k : r.meta->actuator_kinds) (k == "linear" ? linear : rotary) = true;
  return rotary && linear ? "N·m | N" : linear ? "N" : "N·m";
}

void task_plots(const std::vector<Source>& sources, bool overlay, std::vector<Plot>& out) {
  Plot error{"task_error",
             "Tracking error in task space",
             "x_d − x per axis of the platform (α in degrees, right axis) and the norm of the "
             "translation error, from the recorded (measured) states.",
             "error (mm)",
             "",
             {}};
  Plot pose{"task_pose",
            "Reference and measured pose",
            "The reference x_d (solid) and the measured pose x (dashed), offsets from home.",
            "offset from home (mm)",
            "",
            {}};
  for (const auto& s : sources) {
    const int c0 = overlay ? s.dash - 1 : 0;
    if (!has_axis(*s.run, 0) && !has_axis(*s.run, 2)) continue;
    error.series.push_back(clause(s, "1:6", "|e| (x, y, z)", c0 + (overlay ? 0 : 3), 2.0));
    if (overlay) continue;
    for (int a = 0; a < 4; ++a) {
      if (!has_axis(*s.run, a)) continue;
      if (a == 3) {
        error.y2label = "α error (deg)";
        error.series.push_back(clause(s, "1:5 axes x1y2", "e α (deg)", 4));
      } else {
        error.series.push_back(
            clause(s, "1:" + std::to_string(2 + a), std::string("e_") + kAxes[a], a));
      }
      if (a < 3) {
        pose.series.push_back(
            clause(s, "1:" + std::to_string(7 + a), std::string(kAxes[a]) + "_d", a, 1.5, 1));
        pose.series.push_back(clause(s, "1:" + std::to_string(11 + a), kAxes[a], a, 1.2, 2));
      }
    }
  }
  out.push_back(error);
  out.push_back(pose);
}

void joint_plots(const std::vector<Source>& sources, std::vector<Plot>& out) {
  Plot joints{"joint_error",
              "Joint tracking error",
              "q_d − q per actuator (rotary in degrees, linear in mm), from the recorded "
              "states and the trajectory's joint reference.",
              "error (deg | mm)",
              "",
              {}};
  Plot efforts{"efforts",
               "Efforts against their limits",
               "The command the supervisor sent per actuator (solid) and its box "
               "[tau_min, tau_max] (dotted), within which the drives may apply it.",
               "effort",
               "",
               {}};
  for (const auto& s : sources) {
    efforts.ylabel = "effort (" + effort_unit(*s.run) + ")";
    for (int i = 0; i < s.run->actuators; ++i) {
      const std::string a = std::to_string(i + 1);
      joints.series.push_back(clause(s, "1:" + std::to_string(15 + 4 * i), "q" + a, i));
      efforts.series.push_back(clause(s, "1:" + std::to_string(16 + 4 * i), "τ" + a, i));
      if (s.dash == 1) {
        efforts.series.push_back(
            clause(s, "1:" + std::to_string(17 + 4 * i), "τ" + a + " min", i, 0.8, 3));
        efforts.series.push_back(
            clause(s, "1:" + std::to_string(18 + 4 * i), "τ" + a + " max", i, 0.8, 3));
      }
    }
  }
  out.push_back(joints);
  out.push_back(efforts);
}

void estimate_and_timeline_plots(const std::vector<Source>& sources,
                                 const std::filesystem::path& dir, std::vector<Plot>& out) {
  Plot estimates{"estimates",
                 "Estimates of the adaptive law",
                 "Φ̂, as the controller driving at each cycle published them (Effort.estimates).",
                 "estimate",
                 "",
                 {}};
  Plot timeline{"timeline",
                "Missed commands and deadline misses",
                "Cumulative: cycles the plant held the last command (no fresh one in time), "
                "and each node's DDS deadline misses from its status.",
                "count",
                "",
                {}};
  for (std::size_t r = 0; r < sources.size(); ++r) {
    const auto& s = sources[r];
    const std::size_t n = s.run->estimates.empty() ? 0 : s.run->estimates.front().size();
    Source est = s;
    est.file = (dir / ("run" + std::to_string(r) + "_estimates.dat")).string();
    const auto& names = s.run->estimate_names;
    for (std::size_t i = 0; i < n && i < 16; ++i)
      estimates.series.push_back(clause(
          est, "1:" + std::to_string(2 + i),
          i < names.size() ? names[i] : "estimate " + std::to_string(i + 1), static_cast<int>(i)));
    timeline.series.push_back(
        clause(s, "1:" + std::to_string(15 + 4 * s.run->actuators), "missed commands", 3, 2.0));
    Source misses = s;
    misses.file = (dir / ("run" + std::to_string(r) + "_misses.dat")).string();
    for (std::size_t k = 0; k < s.run->deadline_misses.size(); ++k) {
      const auto& node = s.run->deadline_misses[k].first;
      std::string c = clause(misses, "1:2", "deadline misses, " + node, static_cast<int>(k));
      c.replace(c.find(" using "), 7, " index " + std::to_string(k) + " using ");
      timeline.series.push_back(c);
    }
  }
  out.push_back(estimates);
  out.push_back(timeline);
}

void internal_force_plot(const std::vector<Source>& sources, std::vector<Plot>& out) {
  Plot force{"internal_force",
             "Internal force against its bound",
             "‖(I − R)τ‖ of the command at the measured pose [4.47] — the part of the efforts "
             "that only squeezes the platform of a redundantly actuated robot — and the "
             "supervisor's bound (internal_force_norm_max, dashed).",
             "internal force (N·m | N)",
             "",
             {}};
  for (const auto& s : sources) {
    if (s.run->internal_force.empty()) continue;
    const int column = 16 + 4 * s.run->actuators;
    force.series.push_back(clause(s, "1:" + std::to_string(column), "‖(I − R)τ‖", 0, 1.5));
    if (s.run->internal_force_bound > 0)
      force.series.push_back(clause(s, "1:" + std::to_string(column + 1), "bound", 3, 1.5, 2));
  }
  out.push_back(force);
}

}  // namespace

std::vector<Plot> plots_of(const std::vector<RunData>& runs, const std::filesystem::path& dir) {
  std::vector<Source> sources;
  for (std::size_t r = 0; r < runs.size(); ++r)
    sources.push_back({(dir / ("run" + std::to_string(r) + ".dat")).string(),
                       runs.size() > 1 ? runs[r].label : "", static_cast<int>(r) + 1, &runs[r]});
  std::vector<Plot> out;
  task_plots(sources, runs.size() > 1, out);
  joint_plots(sources, out);
  estimate_and_timeline_plots(sources, dir, out);
  internal_force_plot(sources, out);
  return out;
}

}  // namespace pkm::report
