// A test binary for test_main.cc: writes a file where tests write theirs (::testing::TempDir()
// and $TMPDIR), and fails when PKM_SCRATCH_PROBE_FAIL is set. scratch_folder_check.cmake runs it.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>

TEST(ScratchProbe, WritesWhereTestsWrite) {
  std::ofstream(::testing::TempDir() + "/written_by_test") << "x";
  const char* tmpdir = std::getenv("TMPDIR");
  ASSERT_NE(tmpdir, nullptr) << "TMPDIR names no folder for the processes a test starts";
  std::ofstream(std::string(tmpdir) + "/written_by_child") << "x";
  EXPECT_EQ(std::getenv("PKM_SCRATCH_PROBE_FAIL"), nullptr) << "failing on request";
}
