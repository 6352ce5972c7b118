#pragma once
// A file of way-points (CSV), as `pkmctl move --file` and an application read it: one way-point
// per line, '#' starts a comment, blank lines skipped.
//   without a header:  x,y,z[,alpha[,duration_s]]  (offsets from home, m and rad)
//   with a header:     the first line names the columns, in any order:
//                        x, y, z, alpha         task space (those missing: 0), or
//                        q1, q2, … q6           joint space, one per actuator (rad or m);
//                        t                      the time it is reached, from the goal's start (s,
//                                               increasing), or
//                        duration_s             its segment's own duration
//   e.g.  t,x,y,z      0.5,0.03,0,-0.02      1.2,0,0.03,-0.02
// A way-point with no time takes `Timing` (a duration, or the bounds).
#include <stdexcept>
#include <string>

#include <pkm/msg/pkm_msgs.h>

#include "pkm/client/motion_client.h"

namespace pkm::client {

/// "file:line:column: what was expected".
class WaypointFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The goal (queued, task or joint space) of the way-points in `path`; throws WaypointFileError.
msg::MotionGoal read_waypoint_file(const std::string& path, const Timing& timing);

}  // namespace pkm::client
