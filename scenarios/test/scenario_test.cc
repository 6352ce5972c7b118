#include <gtest/gtest.h>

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

}  // namespace
}  // namespace pkm::scenarios
