#include "pkm/report/run_data.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "pkm/recording/cdr_json.h"
#include "pkm/recording/mcap.h"
#include "pkm/recording/mcap_series.h"
#include "pkm/robots/parallel_robot.h"
#include "pkm/robots/robot_file.h"

namespace pkm::report {
namespace {

using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr unsigned kStateFlagCommandHeld = 8;  // STATE_FLAG_COMMAND_HELD (idl/pkm_msgs.idl)

std::vector<double> numbers(const json& j, std::size_t n) {
  std::vector<double> v(n, kNaN);
  if (!j.is_array()) return v;
  for (std::size_t i = 0; i < n && i < j.size(); ++i)
    if (j[i].is_number()) v[i] = j[i].get<double>();
  return v;
}

// What the topics hold before they are laid out per cycle.
struct Decoded {
  struct State {
    double t;
    unsigned flags;
    std::vector<double> x, q;
  };
  struct Reference {
    long long segment = -1;
    std::array<double, 4> xd;
    std::vector<double> qd;
  };
  struct Command {
    std::vector<double> tau, lo, hi;
  };
  std::map<long long, State> states;
  std::map<long long, Reference> references;
  std::map<long long, Command> commands;
  std::map<std::pair<std::string, long long>, std::vector<double>> estimates;
  std::map<long long, std::string> active;  // from seq on
  std::vector<json> events;
  std::map<std::string, std::vector<std::pair<long long, double>>> misses;  // node → (seq, n)
  std::optional<PlantResult> result;
  int actuators = 0;
};

void take_setpoints(const json& j, Decoded& d) {
  const auto count = j.value("count", 0u);
  const auto& samples = j["samples"];
  for (std::size_t i = 0; i < count && i < samples.size(); ++i) {
    const auto& s = samples[i];
    const long long index = s.value("index", 0ll), segment = s.value("segment", 0ll);
    auto& r = d.references[index];
    if (segment < r.segment) continue;  // a re-timed reference replaces the older one
    r.segment = segment;
    const auto xd = numbers(s["xd"], 4);
    std::copy(xd.begin(), xd.end(), r.xd.begin());
    r.qd = numbers(s["qd"], s.value("actuator_count", 0u));
  }
}

void take(const std::string& topic, const json& j, Decoded& d) {
  if (topic == "state") {
    const long long seq = j.value("seq", 0ll);
    d.actuators = std::max(d.actuators, j.value("actuator_count", 0));
    if (!d.states.count(seq))  // a re-sent state is the same cycle
      d.states[seq] = {j.value("sim_time_s", 0.0), j.value("flags", 0u),
                       numbers(j["x"], j.value("pose_count", 0u)),
                       numbers(j["q"], j.value("actuator_count", 0u))};
  } else if (topic == "setpoint") {
    take_setpoints(j, d);
  } else if (topic == "command") {
    const auto n = j.value("actuator_count", 0u);
    d.commands[j.value("seq", 0ll)] = {numbers(j["tau"], n), numbers(j["tau_min"], n),
                                       numbers(j["tau_max"], n)};
  } else if (topic == "effort") {
    d.estimates[{j.value("controller_id", ""), j.value("seq", 0ll)}] =
        numbers(j["estimates"], j.value("estimate_count", 0u));
  } else if (topic == "active") {
    d.active[j.value("seq", 0ll)] = j.value("controller_id", "");
  } else if (topic == "events") {
    d.events.push_back(j);
  } else if (topic == "status") {
    d.misses[j.value("node", "")].emplace_back(j.value("last_seq", 0ll),
                                               j.value("deadline_misses", 0.0));
  } else if (topic == "result") {
    d.result = PlantResult{j.value("rmse_translation_mm", 0.0), j.value("rmse_rotation_deg", 0.0),
                           j.value("rmse_joint", 0.0),          j.value("samples", 0ll),
                           j.value("missed_commands", 0ll),     j.value("latency_median_us", 0.0),
                           j.value("latency_p99_us", 0.0),      j.value("fault", false)};
  }
}

// Every message of every file of the recording, decoded by its channel's schema.
Decoded decode(const std::vector<std::filesystem::path>& files,
               std::optional<recording::RunMetadata>& meta) {
  Decoded d;
  std::map<std::string, std::shared_ptr<recording::IdlTypes>> types;  // by IDL text
  for (const auto& file : files) {
    const auto c = recording::read_mcap(file);
    if (!c.leading_magic || !c.error.empty())
      throw std::runtime_error(file.string() + ": " + (c.error.empty() ? "not MCAP" : c.error));
    for (const auto& m : c.metadata)
      if (m.name == recording::kRunMetadataName && !meta)
        meta = recording::RunMetadata::from_map(m.values);
    std::map<std::uint16_t, std::pair<std::string, const recording::McapSchema*>> channels;
    for (const auto& ch : c.channels)
      for (const auto& s : c.schemas)
        if (s.id == ch.schema_id) channels[ch.id] = {ch.topic.substr(ch.topic.rfind('/') + 1), &s};
    for (const auto& msg : c.messages) {
      const auto it = channels.find(msg.channel_id);
      if (it == channels.end()) continue;
      const auto& [topic, schema] = it->second;
      auto& idl = types[schema->data];
      if (!idl) idl = std::make_shared<recording::IdlTypes>(schema->data);
      const auto text = idl->to_json(schema->name, msg.data.data(), msg.data.size());
      if (!text.empty()) take(topic, json::parse(text), d);
    }
  }
  return d;
}

// (x, y, z, α) offsets from home of a state's pose, by the robot's axes (run_metadata.h).
std::array<double, 4> offsets(const std::vector<double>& x, const recording::RunMetadata& m) {
  std::array<double, 4> out = {kNaN, kNaN, kNaN, kNaN};
  for (std::size_t j = 0; j < x.size() && j < m.home.size(); ++j)
    if (const int a = m.axis_slot(j); a >= 0) out[a] = x[j] - m.home[j];
  return out;
}

void lay_out_cycles(const Decoded& d, RunData& run) {
  const std::vector<double> none(static_cast<std::size_t>(d.actuators), kNaN);
  for (const auto& [seq, s] : d.states) {
    run.seq.push_back(seq);
    run.t.push_back(s.t);
    run.held.push_back((s.flags & kStateFlagCommandHeld) != 0);
    run.x.push_back(run.meta ? offsets(s.x, *run.meta)
                             : std::array<double, 4>{kNaN, kNaN, kNaN, kNaN});
    run.q.push_back(s.q);
    const auto r = d.references.find(seq);
    run.xd.push_back(r != d.references.end() ? r->second.xd
                                             : std::array<double, 4>{kNaN, kNaN, kNaN, kNaN});
    run.qd.push_back(r != d.references.end() ? r->second.qd : none);
    const auto c = d.commands.find(seq);
    run.tau.push_back(c != d.commands.end() ? c->second.tau : none);
    run.tau_min.push_back(c != d.commands.end() ? c->second.lo : none);
    run.tau_max.push_back(c != d.commands.end() ? c->second.hi : none);
  }
}

// The active law's estimates: the controller the supervisor announced for each cycle.
void lay_out_estimates(const Decoded& d, RunData& run) {
  for (std::size_t k = 0; k < run.seq.size(); ++k) {
    auto active = d.active.upper_bound(run.seq[k]);
    if (active == d.active.begin()) continue;
    const auto e = d.estimates.find({std::prev(active)->second, run.seq[k]});
    if (e == d.estimates.end() || e->second.empty()) continue;
    if (run.estimates.empty() && run.meta && run.meta->estimate_names.count(e->first.first))
      run.estimate_names = run.meta->estimate_names.at(e->first.first);
    run.estimate_t.push_back(run.t[k]);
    run.estimates.push_back(e->second);
  }
}

double time_of(const RunData& run, long long seq) {
  const auto it = std::lower_bound(run.seq.begin(), run.seq.end(), seq);
  if (it == run.seq.end()) return run.t.empty() ? 0.0 : run.t.back();
  return run.t[static_cast<std::size_t>(it - run.seq.begin())];
}

// Stops, resets, swaps and failovers each; the other events (trips: a saturation, a late
// effort) once per reason and second, so that a run with thousands of them stays readable.
void lay_out_marks(const Decoded& d, RunData& run) {
  std::map<std::pair<std::string, long long>, int> seen;
  for (const auto& e : d.events) {
    Mark m;
    m.t = time_of(run, e.value("seq", 0ll) > 0 ? e.value("seq", 0ll) : e.value("cycle", 0ll));
    m.reason = e.value("reason", "");
    m.node = e.value("node", "");
    m.text = e.value("text", "");
    const std::string stop = e.value("stop", "STOP_NONE");
    m.stop_category = stop == "STOP_CAT0"   ? 0
                      : stop == "STOP_CAT1" ? 1
                      : stop == "STOP_CAT2" ? 2
                                            : -1;
    if (m.reason.rfind("REASON_", 0) == 0) m.reason = m.reason.substr(7);
    if (m.stop_category >= 0)
      m.kind = "stop";
    else if (m.reason == "RESET")
      m.kind = "reset";
    else if (m.reason == "RESUMED")
      m.kind = "resumed";
    else if (m.reason == "SWAP")
      m.kind = "swap";
    else if (m.reason == "FAILOVER")
      m.kind = "failover";
    else if (m.reason == "SHUTDOWN")
      continue;
    else
      m.kind = "trip";
    if (m.kind == "trip" && seen[{m.reason, std::llround(std::floor(m.t))}]++) continue;
    run.marks.push_back(std::move(m));
  }
}

// ‖(I − R)τ‖ per cycle with R = (Jm⁺)ᵀJmᵀ at the measured pose [4.47], as the supervisor
// checks it (supervisor/limits), on the robot's model rebuilt from the recorded description.
void internal_forces(RunData& run) {
  if (!run.meta || !run.meta->redundant || run.meta->robot_text.empty()) return;
  const robots::ParallelRobot robot(
      robots::parse_robot("the recording's robot", run.meta->robot_text).description);
  const auto& m = *run.meta;
  PoseVector X(robot.home_pose()), zero = PoseVector::Zero(X.size());
  robots::Kinematics k;
  JointMatrix R;
  run.internal_force_bound = m.internal_force_norm_max;
  for (std::size_t c = 0; c < run.t.size(); ++c) {
    for (std::size_t j = 0; j < m.home.size() && j < static_cast<std::size_t>(X.size()); ++j)
      if (const int a = m.axis_slot(j); a >= 0) X[static_cast<int>(j)] = m.home[j] + run.x[c][a];
    double f = kNaN;
    JointVector tau(robot.num_actuators());
    for (int i = 0; i < tau.size(); ++i)
      tau[i] = static_cast<std::size_t>(i) < run.tau[c].size() ? run.tau[c][i] : kNaN;
    if (tau.allFinite() && X.allFinite() &&
        robot.try_kinematics_from_pose(X, zero, k) == robots::GeometryStatus::kOk) {
      robot.internal_force_projector(k, R);
      f = (tau - R * tau).norm();
    }
    run.internal_force.push_back(f);
  }
}

void lay_out(const Decoded& d, RunData& run) {
  run.actuators = d.actuators;
  run.result = d.result;
  lay_out_cycles(d, run);
  lay_out_estimates(d, run);
  lay_out_marks(d, run);
  internal_forces(run);
  for (const auto& [node, seqs] : d.misses) {
    auto& series = run.deadline_misses.emplace_back(node, std::vector<std::array<double, 2>>{});
    for (const auto& [seq, n] : seqs) series.second.push_back({time_of(run, seq), n});
  }
  if (!run.meta)
    run.notes.push_back(
        "the recording has no run metadata (a logger before issue 31): the pose "
        "is not drawn against its reference");
  if (d.states.empty()) run.notes.push_back("the recording holds no state");
  if (!run.result) run.notes.push_back("the recording holds no result (the run did not end)");
}

}  // namespace

RunData load_run(const std::filesystem::path& file_or_dir) {
  RunData run;
  const auto file =
      std::filesystem::is_directory(file_or_dir) ? file_or_dir / "run.mcap" : file_or_dir;
  const auto files = recording::series_files(file);
  if (!std::filesystem::exists(files.front()))
    throw std::runtime_error(file.string() + ": no such recording");
  run.source = file;
  run.label = std::filesystem::is_directory(file_or_dir) ? file_or_dir.filename().string()
                                                         : file.stem().string();
  if (run.label.empty()) run.label = file_or_dir.parent_path().filename().string();
  const Decoded d = decode(files, run.meta);
  lay_out(d, run);
  return run;
}

}  // namespace pkm::report
