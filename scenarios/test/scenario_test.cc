#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>

#include "pkm/scenarios/scenario.h"
#include "pkm/scenarios/text_proto.h"

namespace pkm::scenarios {
namespace {

const std::filesystem::path kData = PKM_TEST_DATA_DIR;

std::string load_error(const std::string& file) {
  try {
    (void)Scenario::load(kData / file);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioLoader, SyntaxErrorGivesFileLineColumn) {
  const std::string e = load_error("syntax_error.pbtxt");
  EXPECT_NE(e.find("syntax_error.pbtxt:6:"), std::string::npos) << e;
}

TEST(ScenarioLoader, UnknownRobotIsReportedAtItsFieldWithTheValidNames) {
  const std::string e = load_error("unknown_robot.pbtxt");
  EXPECT_NE(e.find("unknown_robot.pbtxt:2:1:"), std::string::npos) << e;
  EXPECT_NE(e.find("scara"), std::string::npos) << e;
  EXPECT_NE(e.find("delta, veloce, dual_v, arrow"), std::string::npos) << e;
}

TEST(ScenarioLoader, LawParameterErrorNamesTheLawAndParameterAtTheController) {
  const std::string e = load_error("bad_parameter.pbtxt");
  EXPECT_NE(e.find("bad_parameter.pbtxt:6:"), std::string::npos) << e;
  EXPECT_NE(e.find("'kp' expects 1 or 3"), std::string::npos) << e;
}

TEST(ScenarioLoader, WrongFrictionSizeSaysWhatWasExpected) {
  const std::string e = load_error("bad_friction.pbtxt");
  EXPECT_NE(e.find("bad_friction.pbtxt:5:"), std::string::npos) << e;
  EXPECT_NE(e.find("expected 1 or 6 values"), std::string::npos) << e;
}

TEST(ScenarioLoader, MissingFileIsAClearError) {
  const std::string e = load_error("no_such_file.pbtxt");
  EXPECT_NE(e.find("cannot read"), std::string::npos) << e;
}

TEST(ScenarioRun, TwiceGivesBitIdenticalResults) {
  const Scenario s = Scenario::load(kData / "small_delta.pbtxt");
  const std::string a = to_json(s.run()), b = to_json(s.run());
  EXPECT_EQ(a, b);
  const auto r = s.run();
  ASSERT_EQ(r.controllers.size(), 2u);
  EXPECT_TRUE(r.has_improvement);
  EXPECT_FALSE(r.controllers[0].run.plant_fault) << r.controllers[0].run.fault;
  EXPECT_GT(r.controllers[0].run.samples, 2000);
  ASSERT_FALSE(r.controllers[1].estimates.empty());
  EXPECT_TRUE(r.controllers[1].estimates[0].has_true_value);
}

TEST(ShippedScenarios, AllLoad) {
  const auto files = shipped_scenarios();
  EXPECT_GE(files.size(), 1u);
  for (const auto& f : files) EXPECT_NO_THROW((void)Scenario::load(f)) << f;
}

// The main job's experiment (exp6) with the loss of issue 11's acceptance: 2 % random drops and a
// 40-cycle burst every 2 s (seeded). Run in-process, as the lockstep cell runs it.
std::filesystem::path exp6_with_loss(const std::string& name, const std::string& drives) {
  std::filesystem::path exp6;
  for (const auto& f : shipped_scenarios())
    if (f.filename().string().rfind("exp6_", 0) == 0) exp6 = f;
  std::ifstream in(exp6);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string old = "drives { one_sample_delay: true }";
  const auto at = text.find(old);
  if (at == std::string::npos) return {};
  text.replace(at, old.size(), "drives { one_sample_delay: true " + drives + " }");
  const auto path = std::filesystem::path(::testing::TempDir()) / (name + ".pbtxt");
  std::ofstream(path) << text;
  return path;
}

// Issue 11's instability, reproduced deterministically in seconds: a 40-cycle burst of lost
// commands every 2 s (the drives hold the last torque) sets the main job's experiment into a
// saturated oscillation that ends the run, the same way twice; random 2 % drops with 10-cycle
// bursts do not. (Holding the last torque is better here than a drive-side PD about the motion
// measured with it, extrapolated straight: 7.6 against 11.5 mm at 500 Hz with 40-cycle bursts;
// the path curves away from a straight line within the burst. The hold needs the reference.) When
// the drive-side command that survives a miss lands, the burst case must finish within 1.5× of the
// lossless RMSE_T and this test turns into that bound.
TEST(LostCommands, ABurstOfLostCommandsSetsTheMainJobsExperimentOffTheSameWayEveryTime) {
  const auto lossless = Scenario::load(exp6_with_loss("exp6_lossless", "")).run();
  const auto burst_file =
      exp6_with_loss("exp6_burst40", "command_loss { burst_cycles: 40 burst_every_s: 2 seed: 3 }");
  ASSERT_FALSE(burst_file.empty());
  const auto burst = Scenario::load(burst_file).run();
  EXPECT_EQ(to_json(burst), to_json(Scenario::load(burst_file).run()));  // reproducible
  const auto mild =
      Scenario::load(exp6_with_loss("exp6_mild",
                                    "command_loss { drop_probability: 0.02 burst_cycles: 10 "
                                    "burst_every_s: 2 seed: 3 }"))
          .run();
  for (std::size_t i = 0; i < burst.controllers.size(); ++i) {
    const double base = lossless.controllers[i].run.rmse_translation_mm;
    const auto& b = burst.controllers[i].run;
    const auto& m = mild.controllers[i].run;
    std::printf(
        "[figure] %s: RMSE_T lossless %.3f mm; 2 %% + 10-cycle bursts %.3f mm (%.2f×); "
        "40-cycle bursts %.1f mm, %s\n",
        burst.controllers[i].label.c_str(), base, m.rmse_translation_mm,
        m.rmse_translation_mm / base, b.rmse_translation_mm,
        b.plant_fault ? b.fault.c_str() : "no fault");
    EXPECT_FALSE(m.plant_fault) << m.fault;
    // Measured 1.05× (RISE) and 2.39× (adaptive RISE: its adaptation runs on cycles whose
    // effort was not applied; issue 11 item 3): bounded, not yet the 1.5× asked.
    EXPECT_LE(m.rmse_translation_mm, 3.0 * base) << burst.controllers[i].label;
    EXPECT_TRUE(b.plant_fault) << burst.controllers[i].label;  // today's defect (issue 11)
    EXPECT_GT(b.rmse_translation_mm, 20 * base);
  }
}

TEST(ScenarioLoader, ALossModelThatIsNoModelIsRefusedAtItsField) {
  for (const char* loss :
       {"command_loss { drop_probability: 1.5 }", "command_loss { burst_cycles: 40 }",
        "command_loss { burst_cycles: -1 }"}) {
    const auto path = exp6_with_loss("exp6_bad_loss", loss);
    ASSERT_FALSE(path.empty());
    std::string e;
    try {
      (void)Scenario::load(path);
    } catch (const ConfigError& x) {
      e = x.what();
    }
    EXPECT_NE(e.find("exp6_bad_loss.pbtxt:"), std::string::npos) << loss << ": " << e;
    EXPECT_NE(e.find("expected"), std::string::npos) << e;
  }
}

}  // namespace
}  // namespace pkm::scenarios
