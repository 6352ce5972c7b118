#include "pkm/supervisor/writer_binding.h"

#include <gtest/gtest.h>

namespace pkm::supervisor {
namespace {

using Verdict = WriterBinding::Verdict;
constexpr WriterBinding::Writer kA = 0xA1, kB = 0xB2, kIntruder = 0x666;

TEST(WriterBinding, EachIdIsBoundToTheFirstWriterThatAnswersUnderIt) {
  WriterBinding b(2);
  EXPECT_EQ(b.on_effort(0, kA), Verdict::kBound);
  EXPECT_EQ(b.on_effort(1, kB), Verdict::kBound);
  EXPECT_EQ(b.on_effort(0, kA), Verdict::kBound);
  EXPECT_EQ(b.writer_of(0), kA);
  EXPECT_EQ(b.writer_of(1), kB);
  EXPECT_EQ(b.conflict().controller, -1);
}

TEST(WriterBinding, TwoWritersForOneIdBeforeTheStartAreTheGatesConflict) {
  WriterBinding b(2);
  b.on_effort(0, kA);
  EXPECT_EQ(b.on_effort(0, kIntruder), Verdict::kForeign);
  EXPECT_EQ(b.on_effort(0, kB), Verdict::kForeign);  // the first conflict is the one named
  EXPECT_EQ(b.conflict().controller, 0);
  EXPECT_EQ(b.conflict().first, kA);
  EXPECT_EQ(b.conflict().second, kIntruder);
  EXPECT_EQ(b.writer_of(0), kA) << "a conflict does not move the binding";
}

TEST(WriterBinding, OnceRunningASecondWriterIsRefusedNotAConflict) {
  WriterBinding b(1);
  b.on_effort(0, kA);
  b.start();
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(b.on_effort(0, kIntruder), Verdict::kForeign);
  EXPECT_EQ(b.on_effort(0, kA), Verdict::kBound);
  EXPECT_EQ(b.conflict().controller, -1);
}

TEST(WriterBinding, AControllerRestartedAfterItsWriterIsGoneIsAcceptedAgain) {
  WriterBinding b(1);
  b.on_effort(0, kA);
  b.start();
  EXPECT_EQ(b.on_effort(0, kB), Verdict::kForeign);  // the new process, before the old is gone
  b.on_writer_gone(kA);
  EXPECT_EQ(b.on_effort(0, kB), Verdict::kBound);
  EXPECT_EQ(b.on_effort(0, kA), Verdict::kForeign) << "the old writer, were it back, is not";
}

TEST(WriterBinding, AConflictEndsWhenOneOfItsWritersIsGone) {
  WriterBinding b(1);
  b.on_effort(0, kA);
  b.on_effort(0, kIntruder);
  b.on_writer_gone(kIntruder);
  EXPECT_EQ(b.conflict().controller, -1);
  EXPECT_EQ(b.on_effort(0, kA), Verdict::kBound);
  WriterBinding c(1);
  c.on_effort(0, kA);
  c.on_effort(0, kIntruder);
  c.on_writer_gone(kA);  // the first one left: the other is the id's only writer
  EXPECT_EQ(c.conflict().controller, -1);
  EXPECT_EQ(c.writer_of(0), kIntruder);
}

TEST(WriterBinding, AnUnknownWriterOrIdIsNeverBound) {
  WriterBinding b(1);
  EXPECT_EQ(b.on_effort(0, 0), Verdict::kForeign);
  EXPECT_EQ(b.on_effort(1, kA), Verdict::kForeign);
  EXPECT_EQ(b.on_effort(-1, kA), Verdict::kForeign);
  EXPECT_EQ(b.writer_of(0), 0u);
}

}  // namespace
}  // namespace pkm::supervisor
