// What `pkmctl launch` says of a run, from typed messages alone: the stop that ended it (a
// resumed reset clears the stops before it, whatever the events' wording), ok only for a run
// that did what was asked, and the JSON a script reads.
#include "launch_report.h"

#include <gtest/gtest.h>

namespace pkmctl {
namespace {

pkm::msg::Event event(pkm::msg::EventReason reason, pkm::msg::StopCategory stop, std::uint64_t seq,
                      const char* text = "words are not an interface") {
  pkm::msg::Event e;
  e.node("supervisor");
  e.reason(reason);
  e.stop(stop);
  e.seq(seq);
  e.cycle(seq);
  e.text(text);
  return e;
}

RunReport finished_run() {
  RunReport r;
  r.graph = "g";
  r.scenario = "s";
  r.robot = "delta";
  r.run_dir = "runs/g-1";
  r.controller = "arise";
  r.realtime = true;
  r.nodes = {{"plant", "drive_loop", 0, std::nullopt},
             {"supervisor", "drive_loop", 0, std::nullopt}};
  pkm::msg::RunResult result;
  result.samples(2401);
  result.latency_count(2401);
  result.latency_median_us(45.5);
  result.latency_p99_us(90.5);
  result.latency_p999_us(120.5);
  result.latency_max_us(300.25);
  r.result = result;
  return r;
}

TEST(LaunchReport, AResumedResetClearsTheStopsBeforeItAndOnlyThose) {
  using namespace pkm::msg;
  std::vector<Event> events = {event(REASON_NON_FINITE, STOP_CAT0, 500),
                               event(REASON_OPERATOR_STOP, STOP_CAT1, 600)};
  ASSERT_NE(final_stop(events), nullptr);
  EXPECT_EQ(final_stop(events)->seq(), 500u);  // the first stop ended the run
  events.push_back(event(REASON_RESET, STOP_NONE, 700, "reset by pkmctl: running"));
  EXPECT_EQ(final_stop(events)->seq(), 500u) << "a reset accepted is not yet a run resumed";
  events.push_back(event(REASON_RESUMED, STOP_NONE, 800, "resumed, in any words"));
  EXPECT_EQ(final_stop(events), nullptr);
  events.push_back(event(REASON_WORKSPACE_LIMIT, STOP_CAT1, 900));
  ASSERT_NE(final_stop(events), nullptr);
  EXPECT_EQ(final_stop(events)->seq(), 900u);
  // Prose that says "reset by … : running" under another reason resumes nothing.
  EXPECT_NE(final_stop({event(REASON_NON_FINITE, STOP_CAT0, 1),
                        event(REASON_NONE, STOP_NONE, 2, "reset by pkmctl: running (segment 1)")}),
            nullptr);
}

TEST(LaunchReport, OkOnlyWhenNotInterruptedNotStoppedAndEveryProcessExited0) {
  auto r = finished_run();
  EXPECT_TRUE(ok(r));
  r.nodes[1].exit = 137;
  EXPECT_FALSE(ok(r));
  r = finished_run();
  r.interrupted = true;
  EXPECT_FALSE(ok(r));
  r = finished_run();
  r.events.push_back(event(pkm::msg::REASON_NON_FINITE, pkm::msg::STOP_CAT0, 5));
  EXPECT_FALSE(ok(r));
}

TEST(LaunchReport, TheJsonCarriesTheStopTheLatencyAndEscapedText) {
  auto r = finished_run();
  r.events.push_back(event(pkm::msg::REASON_NON_FINITE, pkm::msg::STOP_CAT0, 500,
                           "effort \"tau\" of c0\tnon_finite"));
  const auto j = to_json(r);
  EXPECT_EQ(j["ok"], false);
  EXPECT_EQ(j["mode"], "realtime");
  EXPECT_EQ(j["stop"]["seq"], 500);
  EXPECT_EQ(j["stop"]["category"], 0);
  EXPECT_EQ(j["stop"]["text"], "effort \"tau\" of c0\tnon_finite");
  EXPECT_EQ(j["latency_us"]["count"], 2401);
  EXPECT_DOUBLE_EQ(j["latency_us"]["max"].get<double>(), 300.25);
  EXPECT_EQ(j["nodes"][1]["process"], "drive_loop");
  EXPECT_EQ(j["nodes"][1]["state"], "unknown");  // it never reported
  EXPECT_EQ(j["active"]["by"], "graph");
  // The text round-trips through a JSON parser: quotes and tabs escaped.
  EXPECT_EQ(nlohmann::ordered_json::parse(j.dump())["events"][0]["text"], j["stop"]["text"]);
  r.result.reset();  // the plant died before its end
  EXPECT_TRUE(to_json(r)["latency_us"].is_null());
  EXPECT_TRUE(to_json(r)["plant"].is_null());
}

// An open-ended cell is asked to run until it is stopped: the Ctrl-C and the stop to rest that
// ends it are a success; any other stop left standing, or a node that failed, is not.
TEST(LaunchReport, AnOpenEndedCellEndedByItsStopToRestIsOkAndOnlyThat) {
  using namespace pkm::msg;
  RunReport r = finished_run();
  r.open_ended = true;
  r.interrupted = true;
  r.events = {event(REASON_SHUTDOWN, STOP_CAT1, 5000)};
  EXPECT_TRUE(ok(r));
  EXPECT_EQ(to_json(r)["open_ended"], true);
  std::FILE* out = std::tmpfile();
  print_text(r, out);
  std::rewind(out);
  char line[256] = {};
  ASSERT_NE(std::fgets(line, sizeof line, out), nullptr);
  std::fclose(out);
  EXPECT_NE(std::string(line).find("ended as asked"), std::string::npos) << line;
  r.events = {event(REASON_WORKSPACE_LIMIT, STOP_CAT1, 4000),
              event(REASON_SHUTDOWN, STOP_CAT1, 5000)};
  EXPECT_FALSE(ok(r)) << "a trip before the end still stands";
  r.events = {event(REASON_SHUTDOWN, STOP_CAT1, 5000)};
  r.nodes[0].exit = 1;
  EXPECT_FALSE(ok(r));
  r.nodes[0].exit = 0;
  r.open_ended = false;
  EXPECT_FALSE(ok(r)) << "a run with an end, interrupted, did not do what was asked";
}

}  // namespace
}  // namespace pkmctl
