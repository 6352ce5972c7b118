// The main of every test binary: GoogleTest's, plus a private scratch folder per run and a
// report of a test that hangs (hang_report.h).
//
// Why: the tests write graphs, run folders and recordings (tens of MB each) under
// ::testing::TempDir(), and the processes they start write under $TMPDIR. Left behind, one full
// suite left ~4 GB in /tmp; repeated runs filled the disk the CI shares, and its build failed
// ("No space left on device"). Each run now works in its own folder, named in TEST_TMPDIR and
// TMPDIR (inherited by every process it starts), removed when every test passed and kept —
// with its path printed — when one failed, for the person reading the failure.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>

#include "hang_report.h"

namespace {

/// <TEST_TMPDIR or TMPDIR or /tmp>/pkm-test-XXXXXX, created; empty when it cannot be made.
std::string make_scratch_folder() {
  std::string parent = "/tmp";
  for (const char* name : {"TEST_TMPDIR", "TMPDIR"}) {
    const char* value = std::getenv(name);
    if (value && *value) {
      parent = value;
      break;
    }
  }
  std::error_code ignored;
  std::filesystem::create_directories(parent, ignored);
  std::string pattern = parent + "/pkm-test-XXXXXX";
  if (!mkdtemp(pattern.data())) return {};
  return pattern;
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  // Line by line: what a test printed before CTest killed it (a timeout) is in its output.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  pkm::testing::install_hang_watchdog();
  const std::string scratch = make_scratch_folder();
  if (!scratch.empty()) {
    setenv("TEST_TMPDIR", scratch.c_str(), 1);  // ::testing::TempDir()
    setenv("TMPDIR", scratch.c_str(), 1);       // the processes the tests start
  }
  const int status = RUN_ALL_TESTS();
  if (scratch.empty()) return status;
  if (status == 0) {
    std::error_code ignored;
    std::filesystem::remove_all(scratch, ignored);
  } else {
    std::fprintf(stderr, "test files kept in %s\n", scratch.c_str());
  }
  return status;
}
