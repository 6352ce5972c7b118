// A build-tree program finds the shipped files in the source tree it was built from.
#include "pkm/layout.h"

#include <gtest/gtest.h>

namespace {

TEST(Layout, ABuildTreeProgramFindsTheSourceTreesShippedFiles) {
  const auto dir = pkm::layout::shipped_dir();
  EXPECT_EQ(dir, std::filesystem::path(PKM_SOURCE_DIR).lexically_normal());
  EXPECT_TRUE(
      std::filesystem::exists(pkm::layout::shipped_file("deploy/dds/cyclone_loopback.xml")));
  EXPECT_TRUE(std::filesystem::exists(
      pkm::layout::shipped_file("scenarios/files/exp6_delta_rise_vs_adaptive_rise_payload.pbtxt")));
}

}  // namespace
