#pragma once
// The test binaries' hang report (hang_report.cc): installed by their main.
namespace pkm::testing {

/// With PKM_TEST_WATCHDOG_S=N (> 0): a test still running N s after it started prints every
/// process and thread of the test with where it waits, kills the processes it started and
/// fails the binary. Without it: nothing.
void install_hang_watchdog();

}  // namespace pkm::testing
