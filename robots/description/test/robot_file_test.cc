// Robot description files: the shipped ones equal the catalogue to the bit and survive a round
// trip; one's own file is refused, naming the field and where it was written, for each way a
// robot can be wrong (syntax, a missing field, a negative mass, an unreachable home, a
// workspace the robot cannot serve).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "pkm/robots/catalogue.h"
#include "pkm/robots/robot_file.h"

namespace pkm::robots {
namespace {

namespace fs = std::filesystem;

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// Line (1-based) of the first occurrence of `needle` in `text`.
int line_of(const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

// The error of loading `text` as a file, or "" when it loads.
std::string refusal(const std::string& text) {
  const fs::path path = fs::path(::testing::TempDir()) / "my_robot.pbtxt";
  std::ofstream(path) << text;
  try {
    (void)load_robot_file(path);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string delta() {
  return shipped_robot_text("delta");
}

TEST(RobotFile, EveryShippedFileIsTheCatalogueRobotAndReadsBackToTheBit) {
  for (auto name : robot_names()) {
    SCOPED_TRACE(std::string(name));
    const auto file =
        load_robot_file(fs::path(PKM_ROBOT_FILES_DIR) / (std::string(name) + ".pbtxt"));
    const RobotDescription shipped = robot_description(name);
    EXPECT_EQ(to_robot_text(file.description), to_robot_text(shipped));
    // The written form reads back to the same description (every double exact).
    const auto again = parse_robot("round trip", to_robot_text(shipped)).description;
    EXPECT_EQ(to_robot_text(again), to_robot_text(shipped));
    EXPECT_TRUE(same_geometry(again, shipped));
    EXPECT_EQ(again.nominal_parameters, shipped.nominal_parameters);
    EXPECT_EQ(again.workspace_min, shipped.workspace_min);
  }
}

TEST(RobotFile, TheTuningReadsAndWritesEveryL1ValueByName) {
  const auto arrow = robot_description("arrow");
  const std::vector<std::pair<std::string, double>> expected = {
      {"am", -1000.0},     {"lambda", 725.0},   {"z", 5765.0},       {"xi", 1e6},
      {"theta_max", 35.0}, {"sigma_max", 35.0}, {"filter_zeta", 0.7}};
  EXPECT_EQ(arrow.tuning.l1, expected);
  EXPECT_EQ(parse_robot("again", to_robot_text(arrow)).description.tuning.l1, expected);
  EXPECT_EQ(robot_description("veloce").tuning.l1.size(), 4u);
  EXPECT_TRUE(robot_description("delta").tuning.l1.empty());
}

TEST(RobotFile, TheWorkspaceCheckMeasuresEachShippedRobot) {
  for (auto name : robot_names()) {
    const auto r = check_workspace(robot_description(name));
    SCOPED_TRACE(std::string(name));
    EXPECT_GE(r.poses, 125);
    EXPECT_LT(r.max_round_trip, 1e-9);
    EXPECT_GT(r.min_mass_eigenvalue, 0.0);
    EXPECT_LE(r.worst_condition, robot_description(name).max_condition_number);
    EXPECT_GE(r.min_transmission, robot_description(name).min_transmission);
  }
}

TEST(RobotFile, OnesOwnDeltaWithOtherGeometryAndMassesLoads) {
  std::string text = delta();
  for (int i = 0; i < 3; ++i)
    text = replaced(text, "link_length_m: 0.48\n", "link_length_m: 0.5\n");
  text = replaced(text, "value: 0.431", "value: 0.6");
  text = replaced(text, "name: \"delta\"", "name: \"my_delta\"");
  const auto r = parse_robot("my_delta.pbtxt", text);
  EXPECT_EQ(r.description.name, "my_delta");
  EXPECT_EQ(r.description.chains[2].link_length_m, 0.5);
  EXPECT_EQ(r.description.nominal_parameters[0], 0.6);
  EXPECT_FALSE(same_geometry(r.description, robot_description("delta")));
}

TEST(RobotFile, ASyntaxErrorIsRefusedAtItsLineAndColumn) {
  const std::string text = replaced(delta(), "home: -0.42", "home: -0.42 }");
  const std::string e = refusal(text);
  EXPECT_NE(e.find("my_robot.pbtxt:" + std::to_string(line_of(text, "home: -0.42 }")) + ":"),
            std::string::npos)
      << e;
}

TEST(RobotFile, AMissingFieldIsRefusedNamingIt) {
  std::string text = replaced(delta(), "  link_length_m: 0.48\n", "");
  std::string e = refusal(text);
  EXPECT_NE(e.find("chain[0].link_length_m: "), std::string::npos) << e;
  EXPECT_NE(e.find("expected the link's length > 0 m"), std::string::npos) << e;
  text = replaced(delta(), "platform_mass_parameter: \"plate_mass_kg\"\n", "");
  e = refusal(text);
  EXPECT_NE(e.find("platform_mass_parameter: expected the name of one of the robot's parameters"),
            std::string::npos)
      << e;
  e = refusal(replaced(delta(), "  effort_limit: 20\n", ""));
  EXPECT_NE(e.find("chain[0].effort_limit: expected the actuator's effort limit > 0"),
            std::string::npos)
      << e;
}

TEST(RobotFile, ANegativeMassIsRefusedAtItsValue) {
  const std::string text = replaced(delta(), "value: 0.431", "value: -0.431");
  const std::string e = refusal(text);
  EXPECT_NE(e.find(":" + std::to_string(line_of(text, "value: -0.431")) + ":"), std::string::npos)
      << e;
  EXPECT_NE(e.find("parameter[0].value: expected plate_mass_kg > 0"), std::string::npos) << e;
}

TEST(RobotFile, SensorFiguresThatAreNoneOfTheRobotsAreRefusedNamingThem) {
  const std::string text =
      delta() + "sensors {\n  encoder_counts_per_turn: 4096\n  position_noise_std: -1e-5\n}\n";
  std::string e = refusal(text);
  EXPECT_NE(e.find(":" + std::to_string(line_of(text, "position_noise_std: -1e-5")) + ":"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("sensors.position_noise_std: expected a standard deviation ≥ 0"),
            std::string::npos)
      << e;
  e = refusal(delta() + "sensors { encoder_counts_per_mm: 100 }\n");
  EXPECT_NE(e.find("sensors.encoder_counts_per_mm: a rotary robot's encoders count per turn"),
            std::string::npos)
      << e;
  EXPECT_EQ(refusal(delta() + "sensors { encoder_counts_per_turn: 4096 }\n"), "");
}

TEST(RobotFile, AnUnreachableHomeIsRefused) {
  const std::string text = replaced(delta(), "home: -0.42", "home: -0.9");
  const std::string e = refusal(text);
  EXPECT_NE(e.find("home"), std::string::npos) << e;
  EXPECT_NE(e.find("unreachable"), std::string::npos) << e;
}

TEST(RobotFile, AWorkspaceTheRobotCannotServeIsRefusedNamingThePose) {
  // 0.35 m below home the plate is beyond the arms' and forearms' reach.
  const std::string text = replaced(delta(), "    z: -0.02\n", "    z: -0.35\n");
  const std::string e = refusal(text);
  EXPECT_NE(e.find("workspace"), std::string::npos) << e;
  EXPECT_NE(e.find("from home"), std::string::npos) << e;
  // 0.258 m below home, a corner is reachable but a chain is nearly stretched: singular.
  const std::string near = refusal(replaced(delta(), "    z: -0.02\n", "    z: -0.258\n"));
  EXPECT_NE(near.find("workspace: at offset (-0.07, -0.07, -0.258 m, 0 rad) from home: a chain "
                      "transmits poorly"),
            std::string::npos)
      << near;
  EXPECT_NE(near.find("(min_transmission)"), std::string::npos) << near;
  // A workspace that is fine but a bound the robot misses: the bound is named.
  const std::string strict =
      refusal(replaced(delta(), "max_condition_number: 20", "max_condition_number: 1.2"));
  EXPECT_NE(strict.find("ill conditioned"), std::string::npos) << strict;
  EXPECT_NE(strict.find("(max_condition_number)"), std::string::npos) << strict;
}

TEST(RobotFile, AnUnknownParameterNameIsRefusedListingTheRobotsOwn) {
  const std::string e = refusal(replaced(delta(), "inertia_parameter: \"arm_inertia_kgm2\"",
                                         "inertia_parameter: \"arm_inertia\""));
  EXPECT_NE(e.find("no parameter 'arm_inertia'; expected one of: plate_mass_kg, arm_inertia_kgm2, "
                   "arm_gravity_moment_kgm"),
            std::string::npos)
      << e;
}

}  // namespace
}  // namespace pkm::robots
