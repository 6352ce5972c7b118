#pragma once
// The trajectory node's logic without DDS: which setpoints go out, as what, and when. It streams
// the run's reference (trajectory::RetimedReference) at most kSetpointWindow setpoints ahead of
// the plant's progress, in whole batches (SetpointBatcher), and a resume re-times it from its
// cycle on and streams from there again, as the resume's segment.
#include <cstdint>

#include <pkm/msg/pkm_msgs.h>

#include "pkm/references/joint_reference.h"
#include "pkm/robots/catalogue.h"
#include "pkm/trajectory/retimed_reference.h"
#include "setpoint_stream.h"

namespace pkm::cell {

class TrajectoryStream {
 public:
  /// `trajectory` and `robot` must outlive this; `samples` setpoints of period `dt`.
  TrajectoryStream(const trajectory::Trajectory& trajectory, const robots::ParallelRobot& robot,
                   double dt, long long samples, std::uint64_t robot_id);
  /// Hands `write` every batch the plant's progress allows: the plant reported cycle
  /// `plant_cycle` (−1: none yet), so up to plant_cycle + window setpoints, to the end of a batch.
  template <class Write>
  void fill(long long plant_cycle, int window, Write&& write) {
    while (published_ < samples_ &&
           (published_ <= plant_cycle + window || batcher_.has_open_batch())) {
      batcher_.add(setpoint(published_), write);
      ++published_;
    }
  }
  /// Re-times the reference from `resume` on (its cycle, the pause, the pose it re-enters from)
  /// and streams again from its cycle; throws std::invalid_argument when the reference refuses
  /// it (nothing changes then).
  void resume(const msg::Resume& resume);
  /// An open-ended cell's resume: its reference (the goals) already changed from the resume's
  /// cycle on, so it is not re-timed; streamed again from that cycle, as the resume's segment.
  void restream(const msg::Resume& resume);
  /// Where the robot stood at the reset `resume` re-enters from (an offset from home).
  Xyza reset_pose(const msg::Resume& resume) const;
  /// The setpoint of cycle k, as it goes out (the encoding SetpointBuffer::add reads).
  msg::Setpoint setpoint(long long k) const;
  long long published() const { return published_; }
  std::uint32_t segment() const { return segment_; }

 private:
  const robots::ParallelRobot& robot_;
  trajectory::RetimedReference reference_;
  long long samples_;
  std::uint64_t robot_id_;
  SetpointBatcher batcher_;
  long long published_ = 0;
  std::uint32_t segment_ = 0;
};

}  // namespace pkm::cell
