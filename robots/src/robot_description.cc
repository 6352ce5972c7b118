#include "pkm/robots/robot_description.h"

namespace pkm::robots {

bool same_geometry(const RobotDescription& a, const RobotDescription& b) {
  if (a.axes != b.axes || a.platform != b.platform || a.plate_ratio_m != b.plate_ratio_m ||
      a.home != b.home || a.chains.size() != b.chains.size())
    return false;
  for (std::size_t i = 0; i < a.chains.size(); ++i) {
    const auto &x = a.chains[i], &y = b.chains[i];
    if (x.kind != y.kind || x.origin_m != y.origin_m || x.u != y.u || x.w != y.w ||
        x.arm_length_m != y.arm_length_m || x.link_length_m != y.link_length_m ||
        x.attachment_m != y.attachment_m || x.plate_slide != y.plate_slide ||
        x.branch != y.branch || x.joint_min != y.joint_min || x.joint_max != y.joint_max)
      return false;
  }
  return true;
}

}  // namespace pkm::robots
