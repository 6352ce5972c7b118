#pragma once
// The shipped robot files, compiled in (shipped_robots.cc is generated from files/*.pbtxt).
namespace pkm::robots::detail {

struct ShippedRobot {
  const char* name;
  const char* text;
};
extern const ShippedRobot kShippedRobots[];
extern const int kShippedRobotCount;

}  // namespace pkm::robots::detail
