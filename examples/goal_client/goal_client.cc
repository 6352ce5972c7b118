// A pick-and-place application for an open-ended pkm-cell: where to pick is decided at run time
// (here a stand-in for a vision system: seeded random spots on a tray), each pick and each
// place is sent as a goal, and the next one only once the robot got there.
//   goal_client [--domain D] [--prefix P] [--robot NAME] [--picks N]
// Exit 0 when every goal succeeded; 1 when one was refused or did not end; 2 on a bad option.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include <pkm/client/motion_client.h>

namespace {

using namespace std::chrono_literals;
using pkm::client::MotionClient;

// The "vision system": the next part's spot on the tray, 4 cm × 4 cm, 15 mm below home.
pkm::Xyza next_part(std::mt19937& camera) {
  std::uniform_real_distribution<double> spot(-0.02, 0.02);
  return {spot(camera), spot(camera), -0.015, 0.0};
}

// Sends one motion and waits for its end: true when it succeeded.
bool move(MotionClient& cell, const char* what, const pkm::Xyza& to) {
  pkm::client::Timing timing;  // bounded, as a person would: 0.3 m/s, 3 m/s², 60 m/s³
  timing.max_velocity = 0.3, timing.max_acceleration = 3, timing.max_jerk = 60;
  const auto id = cell.send(cell.move_to(to, timing));
  const auto end = cell.wait(id, 20s);
  std::printf("%-5s (%+.1f, %+.1f, %+.1f) mm: %s", what, to[0] * 1e3, to[1] * 1e3, to[2] * 1e3,
              end ? pkm::client::to_string(end->state()) : "no answer within 20 s");
  if (end && end->state() == pkm::msg::GOAL_REFUSED) std::printf(" (%s)", end->reason().c_str());
  if (end && end->state() == pkm::msg::GOAL_SUCCEEDED)
    std::printf(" in cycles %llu-%llu", static_cast<unsigned long long>(end->start_seq()),
                static_cast<unsigned long long>(end->end_seq()));
  std::printf("\n");
  return end && end->state() == pkm::msg::GOAL_SUCCEEDED;
}

}  // namespace

int main(int argc, char** argv) {
  pkm::client::CellAddress address;
  int picks = 3;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string option = argv[i], value = argv[i + 1];
    if (option == "--domain")
      address.domain = std::atoi(value.c_str());
    else if (option == "--prefix")
      address.prefix = value;
    else if (option == "--robot")
      address.robot = value;
    else if (option == "--picks")
      picks = std::atoi(value.c_str());
    else
      return std::fprintf(stderr, "goal_client: unknown option %s\n", option.c_str()), 2;
  }
  if (argc % 2 == 0)
    return std::fprintf(stderr, "goal_client: %s needs a value\n", argv[argc - 1]), 2;
  MotionClient cell(address, "goal_client");
  if (!cell.connect(30s)) {
    std::fprintf(stderr, "goal_client: no open-ended cell on domain %d, prefix '%s'\n",
                 address.domain, address.prefix.c_str());
    return 1;
  }
  std::mt19937 camera(42);
  const pkm::Xyza place{0.03, 0.0, 0.01, 0.0};  // the conveyor, above the tray
  bool ok = true;
  for (int i = 0; i < picks && ok; ++i)
    ok = move(cell, "pick", next_part(camera)) && move(cell, "place", place);
  ok = ok && move(cell, "home", pkm::Xyza::Zero());
  std::printf("%s\n", ok ? "all goals succeeded" : "stopped: a goal did not succeed");
  return ok ? 0 : 1;
}
