// A test binary for hang_report.cc: its one test starts a child process (a `sleep`, in a
// process group of its own as the system tests' nodes are) and then waits for it, far longer
// than the watchdog allows. hang_report_check.cmake runs it.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

TEST(HangProbe, WaitsForAChildThatNeverEnds) {
  const pid_t child = fork();
  if (child == 0) {
    setpgid(0, 0);
    execl("/bin/sleep", "sleep", "3600", nullptr);
    _exit(127);
  }
  ASSERT_GT(child, 0);
  std::printf("started child %d\n", child);  // printed before the hang: must reach the output
  int status = 0;
  waitpid(child, &status, 0);
  FAIL() << "the child ended";
}
