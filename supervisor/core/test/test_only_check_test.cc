// What adding a supervisor check takes (issue 28): built with PKM_TEST_ONLY_CHECK, one more check
// exists — an enum entry, an entry in limits.cc's table and its function — and everything indexed
// by check follows: the count, the names, the default reactions, the checker's verdict.
#include <gtest/gtest.h>

#include "pkm/robots/catalogue.h"
#include "pkm/supervisor/core_types.h"
#include "pkm/supervisor/limits.h"

namespace pkm::supervisor {
namespace {

static_assert(static_cast<int>(Check::kTestOnly) ==
              static_cast<int>(Check::kSustainedSaturation) + 1);
static_assert(kCheckCount == static_cast<int>(Check::kTestOnly) + 1, "the count follows");

TEST(TestOnlyCheck, TheTableGivesItsNameAndReaction) {
  EXPECT_EQ(to_string(Check::kTestOnly), "test_only");
  EXPECT_TRUE(check_info(Check::kTestOnly).configurable);
  EXPECT_EQ(Reactions().of(Check::kTestOnly), msg::STOP_CAT1) << "its default, from the table";
  EXPECT_EQ(Reactions().of(Check::kSustainedSaturation), msg::STOP_CAT1)
      << "the check before it keeps its own";
}

TEST(TestOnlyCheck, TheCheckerTripsWithItsVerdict) {
  const auto robot = robots::make_robot("delta");
  const int n = robot.num_actuators();
  LimitChecker checker(robot, default_limits(robot), 1e-3);
  const PoseVector X = robot.home_pose();
  const JointVector q = robot.inverse_geometry(X);
  ASSERT_FALSE(checker.check_state(0, q, JointVector::Zero(n), X).tripped);
  JointVector tau = JointVector::Zero(n), out(n);
  tau[0] = 12345.0;
  const auto& r = checker.check_effort(0, tau, out);
  ASSERT_TRUE(r.tripped);
  ASSERT_GE(r.first_trip, 0);
  EXPECT_EQ(r.verdicts[r.first_trip].check, Check::kTestOnly);
  EXPECT_TRUE(out.isZero());
}

}  // namespace
}  // namespace pkm::supervisor
