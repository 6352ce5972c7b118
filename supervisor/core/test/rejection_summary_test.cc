// RejectionSummary: which rejections raise events. Every rejection is counted; a storm raises
// at most one event per check and window; nothing is left unreported at the end.
#include "pkm/supervisor/rejection_summary.h"

#include <gtest/gtest.h>

#include "pkm/testing/allocation_counter.h"

namespace {

using pkm::supervisor::Check;
using pkm::supervisor::RejectionSummary;

TEST(RejectionSummary, TheFirstRejectionOfEachCheckRaisesAnEvent) {
  RejectionSummary s(100);
  EXPECT_TRUE(s.add(Check::kStaleSeq, 2).raise);
  // Another check has its own first: a start-up rejection of one kind hides no other.
  EXPECT_TRUE(s.add(Check::kEffortRate, 4).raise);
  EXPECT_FALSE(s.add(Check::kStaleSeq, 6).raise);
}

TEST(RejectionSummary, AStormRaisesOneEventPerWindowWithTheCountSinceTheLast) {
  RejectionSummary s(100);  // 0.1 s at 1 kHz; a bad effort every cycle for 1 s
  int events = 0;
  std::int64_t reported = 0;
  for (int k = 1; k <= 1000; ++k) {
    const auto d = s.add(Check::kEffortLimit, k);
    EXPECT_EQ(d.total, k);
    if (d.raise) {
      ++events;
      reported += d.unreported;
    }
  }
  // Cycles 1, 101, 201, … 901: ten events, and they report every rejection up to the last.
  EXPECT_EQ(events, 10);
  EXPECT_EQ(reported + s.unreported(Check::kEffortLimit), 1000);
  EXPECT_EQ(s.unreported(Check::kEffortLimit), 99);  // cycles 902–1000: the closing event's
  s.mark_reported(Check::kEffortLimit);
  EXPECT_EQ(s.unreported(Check::kEffortLimit), 0);
  EXPECT_EQ(s.total(Check::kEffortLimit), 1000);
}

TEST(RejectionSummary, RejectionsAWindowApartEachRaiseAnEvent) {
  RejectionSummary s(50);                         // 0.1 s at 500 Hz
  EXPECT_TRUE(s.add(Check::kStaleSeq, 1).raise);  // a start-up artefact …
  const auto d = s.add(Check::kStaleSeq, 838);    // … does not hide the next one
  EXPECT_TRUE(d.raise);
  EXPECT_EQ(d.unreported, 1);
  EXPECT_EQ(d.total, 2);
}

TEST(RejectionSummary, ACycleFromThePastOpensNoWindow) {
  RejectionSummary s(100);
  EXPECT_TRUE(s.add(Check::kOutOfOrderSeq, 500).raise);
  EXPECT_FALSE(s.add(Check::kOutOfOrderSeq, 10).raise);
  EXPECT_EQ(s.unreported(Check::kOutOfOrderSeq), 1);
  EXPECT_TRUE(s.add(Check::kOutOfOrderSeq, 600).raise);
  EXPECT_EQ(s.unreported(Check::kOutOfOrderSeq), 0);
}

TEST(RejectionSummary, ABadWindowIsRefused) {
  EXPECT_THROW(RejectionSummary(0), std::invalid_argument);
  EXPECT_THROW(RejectionSummary(-1), std::invalid_argument);
}

TEST(RejectionSummary, AddAllocatesNothing) {
  RejectionSummary s(1000);
  const pkm::testing::AllocationScope scope;
  for (int k = 0; k < 10000; ++k) (void)s.add(Check::kStaleSeq, k);
  EXPECT_EQ(scope.allocations(), 0u);
}

}  // namespace
