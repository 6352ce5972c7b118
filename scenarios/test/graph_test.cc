// Graph files: defaults, node lookup, and every malformed input reported at file:line:column.
#include <fstream>

#include <gtest/gtest.h>

#include "pkm/config/text_proto.h"
#include "pkm/scenarios/graph.h"

namespace {

using pkm::config::ConfigError;
using pkm::scenarios::Graph;
const std::string kData = PKM_TEST_DATA_DIR;

std::string error_of(const std::string& file) {
  try {
    (void)Graph::load(kData + "/" + file);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Graph, LoadsTheNodesTheScenarioAndTheDefaults) {
  const auto g = Graph::load(kData + "/small_delta_cell.pbtxt");
  EXPECT_EQ(g.name(), "small_delta_cell");
  EXPECT_EQ(g.scenario().spec().robot(), "delta");
  ASSERT_EQ(g.nodes().size(), 5u);
  EXPECT_EQ(g.node("ctrl.ct").controller_id, "ct");
  EXPECT_EQ(g.active_controller(), "ct");  // the only controller
  EXPECT_EQ(g.prefix(), "t/");
  EXPECT_FALSE(g.realtime());
  EXPECT_EQ(g.hold_cycles(), 10);
  EXPECT_EQ(g.effort_deadline_cycles(), 5);
  EXPECT_EQ(g.late_effort_cycles(), 5) << "default: the effort deadline";
  EXPECT_EQ(g.swap_handover_s(), 0.05);
  EXPECT_TRUE(std::filesystem::path(g.spec().scenario_file()).is_absolute());
}

TEST(Graph, TheDefaultCellOfAScenarioHasOneNodeOfEachKind) {
  const auto g = Graph::for_scenario(kData + "/small_delta.pbtxt", 1);
  ASSERT_EQ(g.nodes().size(), 5u);
  EXPECT_EQ(g.active_controller(), "c1");
  EXPECT_EQ(g.nodes_of(pkm::config::CONTROLLER).at(0).controller, 1);
  EXPECT_THROW(Graph::for_scenario(kData + "/small_delta.pbtxt", 2), ConfigError);
}

TEST(Graph, TheEffectiveGraphLoadsBackTheSame) {
  const auto g = Graph::load(kData + "/small_delta_cell.pbtxt");
  const std::string path = ::testing::TempDir() + "/effective_graph.pbtxt";
  {
    std::ofstream out(path);
    out << g.effective_text(17, "x/");
  }
  const auto back = Graph::load(path);
  EXPECT_EQ(back.domain(), 17);
  EXPECT_EQ(back.prefix(), "x/");
  EXPECT_EQ(back.nodes().size(), g.nodes().size());
  EXPECT_EQ(back.active_controller(), "ct");
  EXPECT_EQ(back.spec().scenario_file(), g.spec().scenario_file());
}

TEST(Graph, AnUnknownNodeListsTheNodes) {
  const auto g = Graph::load(kData + "/small_delta_cell.pbtxt");
  try {
    (void)g.node("ctrl.dcal");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("expected one of: trajectory, ctrl.ct, supervisor"),
              std::string::npos)
        << e.what();
  }
}

TEST(Graph, MalformedFilesSayWhereAndWhat) {
  EXPECT_NE(error_of("bad_graph_syntax.pbtxt").find("bad_graph_syntax.pbtxt:2:"), std::string::npos)
      << error_of("bad_graph_syntax.pbtxt");
  const auto size = error_of("bad_graph_effort_size.pbtxt");
  EXPECT_NE(size.find("bad_graph_effort_size.pbtxt:3:"), std::string::npos) << size;
  EXPECT_NE(size.find("expected 1 value or 3 (one per actuator), got 2"), std::string::npos)
      << size;
  const auto check = error_of("bad_graph_check.pbtxt");
  EXPECT_NE(check.find("bad_graph_check.pbtxt:3:"), std::string::npos) << check;
  EXPECT_NE(check.find(
                "unknown check 'torque_limit'; expected one of: wrong_size, non_finite, stale_seq"),
            std::string::npos)
      << check;
  const auto cpu = error_of("bad_graph_cpu.pbtxt");
  EXPECT_NE(cpu.find("bad_graph_cpu.pbtxt:3:"), std::string::npos) << cpu;
  EXPECT_NE(cpu.find("expected a CPU number ≥ 0 (or -1: not pinned)"), std::string::npos) << cpu;
  const auto rate = error_of("bad_graph_rate.pbtxt");
  EXPECT_NE(rate.find("bad_graph_rate.pbtxt:3:"), std::string::npos) << rate;
  EXPECT_NE(rate.find("expected a rate ≥ 0 (0: no cap)"), std::string::npos) << rate;
}

// A graph of small_delta_rt (500 Hz) with `text` added, loaded; the error, or "(no error)".
std::string error_of_text(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name + ".pbtxt";
  std::ofstream(path) << "scenario_file: \"" << kData << "/small_delta_rt.pbtxt\"\n"
                      << text << "\n";
  try {
    (void)Graph::load(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

// Safety settings fail closed: what would switch a check or a stop off silently is an error at
// file:line:column.
TEST(Graph, AReactionWithoutAStopIsAnError) {
  const auto e = error_of_text("no_stop", "supervisor {\n  reaction { check: \"workspace\" }\n}");
  EXPECT_NE(e.find("no_stop.pbtxt:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("expected a stop for 'workspace'"), std::string::npos) << e;
}

TEST(Graph, ChecksWithNoSafeEffortMustStop) {
  for (const char* check :
       {"non_finite", "workspace", "geometry", "wrong_size", "controller_lost"}) {
    const auto e = error_of_text("must_stop", "supervisor {\n  reaction { check: \"" +
                                                  std::string(check) + "\" stop: STOP_NONE }\n}");
    EXPECT_NE(e.find("must_stop.pbtxt:3:"), std::string::npos) << e;
    EXPECT_NE(e.find("'" + std::string(check) + "' must stop"), std::string::npos) << e;
  }
  // Where rejecting the sample is safe, no stop is a choice.
  EXPECT_EQ(error_of_text("may_pass",
                          "supervisor { reaction { check: \"stale_seq\" stop: "
                          "STOP_NONE } }"),
            "(no error)");
}

TEST(Graph, ANonFiniteInternalForceBoundIsAnError) {
  for (const char* v : {"nan", "inf"}) {
    const auto e = error_of_text(
        "force_bound", "supervisor {\n  internal_force_norm_max: " + std::string(v) + "\n}");
    EXPECT_NE(e.find("force_bound.pbtxt:3:"), std::string::npos) << e;
    EXPECT_NE(e.find("expected a finite bound ≥ 0 (0: off)"), std::string::npos) << e;
  }
  const auto c =
      error_of_text("force_component", "supervisor { internal_force_component_max: nan }");
  EXPECT_NE(c.find("expected a finite bound ≥ 0"), std::string::npos) << c;
}

TEST(Graph, TheWatchdogsAreBoundedAndTheSupervisorsIsTheShorter) {
  // Equal periods (the main graph had 100 and 100): the drives' torque off would win the race.
  const auto equal = error_of_text(
      "watchdogs", "supervisor {\n  effort_deadline_cycles: 100\n}\nplant { hold_cycles: 100 }");
  EXPECT_NE(equal.find("watchdogs.pbtxt:3:"), std::string::npos) << equal;
  EXPECT_NE(equal.find("expected fewer cycles than the plant's hold_cycles (100)"),
            std::string::npos)
      << equal;
  // The defaults (5 against 10) are in order; a deadline alone above the default hold is not.
  EXPECT_EQ(error_of_text("defaults", ""), "(no error)");
  EXPECT_NE(error_of_text("deadline", "supervisor { effort_deadline_cycles: 10 }")
                .find("hold_cycles (10)"),
            std::string::npos);
  // At 500 Hz the drives hold a stale torque at most 250 cycles (0.5 s).
  const auto hold = error_of_text("hold", "plant {\n  hold_cycles: 251\n}");
  EXPECT_NE(hold.find("hold.pbtxt:3:"), std::string::npos) << hold;
  EXPECT_NE(hold.find("expected at most 250 cycles (0.5 s at 500 Hz)"), std::string::npos) << hold;
  EXPECT_EQ(error_of_text("hold_ok", "plant { hold_cycles: 250 }"), "(no error)");
  // A late effort is forwarded at most as late as the deadline (later, its controller is lost).
  const auto late = error_of_text("late", "supervisor {\n  late_effort_cycles: 6\n}");
  EXPECT_NE(late.find("late.pbtxt:3:3:"), std::string::npos) << late;
  EXPECT_NE(late.find("expected a cycle count from 0 to effort_deadline_cycles (5)"),
            std::string::npos)
      << late;
  EXPECT_EQ(error_of_text("late_ok", "supervisor { late_effort_cycles: 0 }"), "(no error)");
}

// A split recording's bounds: files big and long enough to hold more than the schemas each repeats.
TEST(Graph, TheLoggersFileBoundsAreCheckedWhereWritten) {
  const auto small = error_of_text("small", "logger {\n  max_file_bytes: 1000\n}");
  EXPECT_NE(small.find("small.pbtxt:3:3:"), std::string::npos) << small;
  EXPECT_NE(small.find("expected 0 (no bound) or at least 4194304 bytes"), std::string::npos)
      << small;
  for (const char* seconds : {"-1", "0.5", "inf"}) {
    const auto e =
        error_of_text("seconds", std::string("logger {\n  max_file_seconds: ") + seconds + "\n}");
    EXPECT_NE(e.find("seconds.pbtxt:3:3:"), std::string::npos) << e;
    EXPECT_NE(e.find("expected 0 (no bound) or a duration ≥ 1 s"), std::string::npos) << e;
  }
  EXPECT_EQ(error_of_text("split_ok", "logger { max_file_bytes: 4194304 max_file_seconds: 1 }"),
            "(no error)");
  for (const char* seconds : {"-0.1", "11", "nan"}) {
    const auto e =
        error_of_text("chunk", std::string("logger {\n  chunk_seconds: ") + seconds + "\n}");
    EXPECT_NE(e.find("chunk.pbtxt:3:3:"), std::string::npos) << e;
    EXPECT_NE(e.find("expected 0 (0.5 s) or a duration up to 10 s"), std::string::npos) << e;
  }
  EXPECT_EQ(error_of_text("chunk_ok", "logger { chunk_seconds: 2 compression: COMPRESSION_NONE }"),
            "(no error)");
  for (const char* level : {"-8", "20"}) {
    const auto e =
        error_of_text("level", std::string("logger {\n  compression_level: ") + level + "\n}");
    EXPECT_NE(e.find("level.pbtxt:3:3:"), std::string::npos) << e;
    EXPECT_NE(e.find("expected 0 (zstd level 1) or a zstd level from -7"), std::string::npos) << e;
  }
  EXPECT_EQ(error_of_text("level_ok", "logger { compression_level: -4 }"), "(no error)");
}

// A reset's re-timing: its lead and its re-entry are durations in range, reported where written.
TEST(Graph, AResumesLeadAndReEntryAreBoundedDurations) {
  const auto lead = error_of_text("lead", "supervisor {\n  resume {\n    lead_s: 0\n  }\n}");
  EXPECT_NE(lead.find("lead.pbtxt:4:"), std::string::npos) << lead;
  EXPECT_NE(lead.find("expected a duration in (0, 5] s"), std::string::npos) << lead;
  const auto reentry = error_of_text("reentry", "supervisor { resume { reentry_s: nan } }");
  EXPECT_NE(reentry.find("reentry.pbtxt:2:"), std::string::npos) << reentry;
  EXPECT_NE(reentry.find("expected a duration in (0, 60] s"), std::string::npos) << reentry;
  EXPECT_EQ(error_of_text("resume_ok", "supervisor { resume { lead_s: 0.5 reentry_s: 2 } }"),
            "(no error)");
}

// The controlled stop's standstill window in seconds: not with standstill_cycles too, and at
// most the 1000 cycles the stop keeps inline (1 s at the Delta's 1 kHz).
TEST(Graph, AStandstillWindowInSecondsIsCheckedAgainstTheRate) {
  const std::string path = ::testing::TempDir() + "/graph_window.pbtxt";
  auto error_with = [&](const std::string& stop) -> std::string {
    std::ofstream(path) << "scenario_file: \"" << kData << "/small_delta.pbtxt\"\n"
                        << "supervisor {\n  controlled_stop { " << stop << " }\n}\n";
    try {
      (void)Graph::load(path);
      return "";
    } catch (const ConfigError& e) {
      return e.what();
    }
  };
  EXPECT_EQ(error_with("standstill_window_s: 0.2"), "");
  const auto both = error_with("standstill_cycles: 40 standstill_window_s: 0.2");
  EXPECT_NE(both.find("graph_window.pbtxt:3:"), std::string::npos) << both;
  EXPECT_NE(both.find("give standstill_cycles or standstill_window_s, not both"), std::string::npos)
      << both;
  const auto too_long = error_with("standstill_window_s: 1.5");
  EXPECT_NE(too_long.find("expected at most 1000 cycles (1.000000 s at 1000 Hz)"),
            std::string::npos)
      << too_long;
}

TEST(Graph, ANodesCpuIsKeptAndUnsetMeansNotPinned) {
  const std::string path = ::testing::TempDir() + "/graph_cpu.pbtxt";
  std::ofstream(path) << "scenario_file: \"" << kData << "/small_delta.pbtxt\"\n"
                      << "node { name: \"trajectory\" kind: TRAJECTORY }\n"
                      << "node { name: \"ctrl\" kind: CONTROLLER cpu: 1 }\n"
                      << "node { name: \"supervisor\" kind: SUPERVISOR cpu: 0 }\n"
                      << "node { name: \"logger\" kind: LOGGER }\n"
                      << "node { name: \"plant\" kind: PLANT_SERVER cpu: -1 }\n";
  const auto g = Graph::load(path);
  EXPECT_EQ(g.node("ctrl").cpu, 1);
  EXPECT_EQ(g.node("supervisor").cpu, 0);  // CPU 0 is a CPU, not "unset"
  EXPECT_EQ(g.node("logger").cpu, -1);
  EXPECT_EQ(g.node("plant").cpu, -1);
  std::ofstream(path + ".effective") << g.effective_text(3, "c/");
  const auto back = Graph::load(path + ".effective");
  EXPECT_EQ(back.node("ctrl").cpu, 1);
  EXPECT_EQ(back.node("supervisor").cpu, 0);
  EXPECT_EQ(back.node("logger").cpu, -1);
}

}  // namespace

namespace {
// Issue 27: a graph's `process` sections, each error at the line of the section that has it.
TEST(Graph, ProcessesNameTheirNodesOnceOnOneHost) {
  const std::string nodes =
      "node { kind: TRAJECTORY }\nnode { name: \"c\" kind: CONTROLLER }\n"
      "node { kind: SUPERVISOR }\nnode { kind: LOGGER }\nnode { kind: PLANT_SERVER }\n";
  const std::string ok_text = nodes + "process { name: \"loop\" node: [\"plant_server\", \"c\"] }";
  EXPECT_EQ(error_of_text("process_ok", ok_text), "(no error)");
  const auto unknown =
      error_of_text("process_unknown", nodes + "\nprocess { name: \"loop\" node: [\"plant\"] }");
  EXPECT_NE(unknown.find("process_unknown.pbtxt:8:24:"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find(
                "no node 'plant' in the graph; expected one of: trajectory, c, supervisor, logger, "
                "plant_server"),
            std::string::npos)
      << unknown;
  const auto twice = error_of_text(
      "process_twice",
      nodes + "process { name: \"a\" node: [\"c\"] }\nprocess { name: \"b\" node: [\"c\"] }");
  EXPECT_NE(twice.find("process_twice.pbtxt:8:"), std::string::npos) << twice;
  EXPECT_NE(twice.find("node 'c' is already in process 'a'"), std::string::npos) << twice;
  const auto same_name =
      error_of_text("process_name", nodes + "process { name: \"logger\" node: [\"c\"] }");
  EXPECT_NE(same_name.find("'logger' names a node"), std::string::npos) << same_name;
  const auto empty = error_of_text("process_empty", nodes + "process { name: \"p\" }");
  EXPECT_NE(empty.find("expected the nodes the process hosts"), std::string::npos) << empty;
}

TEST(Graph, AProcessKnowsItsNodesInTheGraphsOrder) {
  const std::string path = ::testing::TempDir() + "/process_order.pbtxt";
  std::ofstream(path)
      << "scenario_file: \"" << kData << "/small_delta_rt.pbtxt\"\n"
      << "node { kind: TRAJECTORY }\nnode { name: \"c\" kind: CONTROLLER }\n"
         "node { kind: SUPERVISOR }\nnode { kind: LOGGER }\n"
         "node { kind: PLANT_SERVER }\n"
         "process { name: \"loop\" node: [\"plant_server\", \"c\", \"supervisor\"] }\n";
  const auto g = Graph::load(path);
  ASSERT_EQ(g.processes().size(), 1u);
  EXPECT_EQ(g.processes()[0].nodes, (std::vector<std::string>{"c", "supervisor", "plant_server"}));
  ASSERT_NE(g.process_of("supervisor"), nullptr);
  EXPECT_EQ(g.process_of("supervisor")->name, "loop");
  EXPECT_EQ(g.process_of("logger"), nullptr);
  EXPECT_THROW((void)g.process("nope"), ConfigError);
}
}  // namespace
