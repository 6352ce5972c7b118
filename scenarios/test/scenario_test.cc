#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>

#include "pkm/config/text_proto.h"
#include "pkm/robots/catalogue.h"
#include "pkm/scenarios/scenario.h"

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

// No trajectory: a cell that stays up, holding the home pose at rest until it is stopped.
TEST(ScenarioLoader, AScenarioWithoutATrajectoryIsOpenEndedAndHoldsHome) {
  const auto s = Scenario::load(kData / "hold_delta.pbtxt");
  EXPECT_TRUE(s.open_ended());
  EXPECT_EQ(s.samples(), kOpenEndedSamples);
  const auto hold = s.make_trajectory();
  EXPECT_EQ(hold->name(), "hold");
  for (double t : {0.0, 1.0, 86400.0}) {
    const auto x = hold->sample(t);
    EXPECT_EQ(x.position, Xyza::Zero());
    EXPECT_EQ(x.velocity, Xyza::Zero());
    EXPECT_EQ(x.time_s, t);
  }
  try {
    (void)s.run();
    ADD_FAILURE() << "an open-ended scenario ran in-process";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("hold_delta.pbtxt: no trajectory"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(Scenario::load(kData / "small_delta.pbtxt").open_ended());
  EXPECT_EQ(Scenario::load(kData / "small_delta.pbtxt").samples(), 2401);
}

// One's own robot's file names its encoders: a scenario whose plant names none runs with them;
// one that names its own runs with those.
TEST(ScenarioLoader, ARobotFilesSensorsAreThePlantsUnlessTheScenarioNamesItsOwn) {
  const auto dir = std::filesystem::path(::testing::TempDir());
  std::ofstream(dir / "sensed_delta.pbtxt")
      << robots::shipped_robot_text("delta")
      << "sensors { encoder_counts_per_turn: 4096 position_noise_std: 2e-5 "
         "velocity_filter_hz: 150 seed: 9 }\n";
  const std::string scenario =
      "name: \"sensed\"\nrobot_file: \"" + (dir / "sensed_delta.pbtxt").string() +
      "\"\ntrajectory { builtin: \"delta_pick_and_place\" duration_s: 2.4 }\n"
      "controller { label: \"PD\" law: \"pd\" parameter { name: \"kp\" value: 3700 } "
      "parameter { name: \"kd\" value: 60 } }\n";
  const auto own = Scenario::parse("sensed.pbtxt", scenario).sensors_and_drives();
  EXPECT_DOUBLE_EQ(own.encoder_counts_per_unit, 4096 / (2 * M_PI));
  EXPECT_EQ(own.position_noise_std, 2e-5);
  EXPECT_EQ(own.velocity_filter_hz, 150);
  EXPECT_EQ(own.seed, 9u);
  const auto named =
      Scenario::parse("sensed.pbtxt",
                      scenario + "plant { sensors { encoder_counts_per_turn: 100 } }")
          .sensors_and_drives();
  EXPECT_DOUBLE_EQ(named.encoder_counts_per_unit, 100 / (2 * M_PI));
  EXPECT_EQ(named.position_noise_std, 0);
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

// Issue 11's instability, reproduced deterministically in seconds, and its fix. With pure torque
// commands (drives { command: TORQUE }: a lost command holds the last torque) a 40-cycle burst of
// lost commands every 2 s sets the main job's experiment into a saturated oscillation that ends
// the run, the same way every time. With the torque + PD command (the default: the drives run
// the law's PD part on their own measurement along the reference, interpolated over the
// horizon the command carries) and conditional integration in the laws, 2 % random drops plus a
// 40-cycle burst every 2 s — the acceptance load — finish within 1.5× of the lossless RMSE_T.
TEST(LostCommands, TheMainJobsExperimentRidesOutDropsAndBurstsThatPureTorqueCannot) {
  const char* load =
      "command_loss { drop_probability: 0.02 burst_cycles: 40 burst_every_s: 2 seed: 3 }";
  const auto lossless = Scenario::load(exp6_with_loss("exp6_lossless", "")).run();
  const auto torque_file =
      exp6_with_loss("exp6_torque_burst40",
                     "command: TORQUE command_loss { burst_cycles: 40 burst_every_s: 2 seed: 3 }");
  const auto pd_file = exp6_with_loss("exp6_pd_loss", load);
  ASSERT_FALSE(torque_file.empty());
  const auto torque = Scenario::load(torque_file).run();
  EXPECT_EQ(to_json(torque), to_json(Scenario::load(torque_file).run()));  // reproducible
  const auto pd = Scenario::load(pd_file).run();
  EXPECT_EQ(to_json(pd), to_json(Scenario::load(pd_file).run()));
  for (std::size_t i = 0; i < pd.controllers.size(); ++i) {
    const double base = lossless.controllers[i].run.rmse_translation_mm;
    const auto& t = torque.controllers[i].run;
    const auto& p = pd.controllers[i].run;
    std::printf(
        "[figure] %s: RMSE_T lossless %.3f mm; torque + PD, 2 %% + 40-cycle bursts every 2 s "
        "%.3f mm (%.2f×); pure torque, 40-cycle bursts %.1f mm, %s\n",
        pd.controllers[i].label.c_str(), base, p.rmse_translation_mm, p.rmse_translation_mm / base,
        t.rmse_translation_mm, t.plant_fault ? t.fault.c_str() : "no fault");
    EXPECT_TRUE(t.plant_fault) << pd.controllers[i].label;  // the defect, with pure torque
    EXPECT_GT(t.rmse_translation_mm, 20 * base);
    EXPECT_FALSE(p.plant_fault) << p.fault;
    EXPECT_LE(p.rmse_translation_mm, 1.5 * base) << pd.controllers[i].label;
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
