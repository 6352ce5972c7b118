// Two launches in one working directory in the same millisecond get two run folders (they
// shared one: the second's refusal removed the first's folder — seen in the suite, the Fast DDS
// and Cyclone twins of a launch test running at once).
#include "run_folder.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

namespace pkmctl {
namespace {

namespace fs = std::filesystem;

TEST(RunFolder, ASecondClaimOfTheSameMillisecondGetsItsOwnFolder) {
  const fs::path runs = fs::path(::testing::TempDir()) / ("runs_" + std::to_string(getpid()));
  fs::remove_all(runs);
  const auto first = claim_run_folder(runs, "g", 1234);
  std::ofstream(first / "graph.pbtxt") << "the first run's";
  const auto second = claim_run_folder(runs, "g", 1234);
  const auto third = claim_run_folder(runs, "g", 1234);
  EXPECT_EQ(first, runs / "g-1234");
  EXPECT_EQ(second, runs / "g-1234-2");
  EXPECT_EQ(third, runs / "g-1234-3");
  EXPECT_TRUE(fs::exists(first / "graph.pbtxt"));  // untouched
  EXPECT_EQ(claim_run_folder(runs, "g", 1235), runs / "g-1235");
  fs::remove_all(runs);
}

}  // namespace
}  // namespace pkmctl
