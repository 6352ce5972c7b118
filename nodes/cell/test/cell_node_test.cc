// cell::Node in this process, with its real DDS participant on loopback (domain 225): what its
// per-cycle calls cost the real-time path.
#include <chrono>
#include <memory>

#include <gtest/gtest.h>

#include "cell_node.h"
#include "pkm/testing/allocation_counter.h"

using namespace pkm;
using namespace std::chrono_literals;

namespace {

cell::NodeLaunch supervisor_of_the_main_job() {
  cell::NodeLaunch launch;
  launch.options.graph = PKM_SOURCE_DIR "/deploy/graphs/exp6_delta_cell.pbtxt";
  launch.options.node = "supervisor";
  launch.options.domain = 225;  // this test's own
  launch.graph =
      std::make_shared<const scenarios::Graph>(scenarios::Graph::load(launch.options.graph));
  launch.composed = true;  // the host's signals, not the node's: as in pkm-process
  return launch;
}

}  // namespace

// The supervisor polls with a handler that captures its core, link and node: poll() runs every
// cycle, so taking that handler must not allocate (a std::function made from it per call did).
TEST(NodePoll, TakesARequestHandlerWithCapturesWithoutAllocating) {
  cell::Node node(supervisor_of_the_main_job(), config::SUPERVISOR);
  node.set_status_period(1h);  // the periodic status write is the vendor's (it allocates)
  int answered = 0;
  const double a = 1, b = 2, c = 3;  // captures past std::function's small buffer
  const auto on_request = [&](const msg::Request&) { answered += int(a + b + c); };
  (void)node.poll(on_request, "effort");  // the watched topic's name is made once, here
  const pkm::testing::AllocationScope allocations(pkm::testing::AllocationScope::Of::kThisThread);
  for (int cycle = 0; cycle < 1000; ++cycle) (void)node.poll(on_request, "effort");
  EXPECT_EQ(allocations.allocations(), 0u) << "allocations in 1000 polls";
  EXPECT_EQ(answered, 0);  // nobody asked
}
