#pragma once
// The setpoint stream of a run, both ends: the trajectory cuts it into batches
// (SetpointBatcher), the controllers and the plant hold it by index (SetpointBuffer). Pure: no
// DDS participant (the reader is passed in).
#include <cstdint>
#include <vector>

#include <pkm/msg/pkm_msgs.h>

#include "pkm/runtime/node_loop.h"
#include "pkm/trajectory/trajectory.h"

namespace pkm::cell {

/// The reference sample in a setpoint: xd, xd_dot, xd_ddot are the trajectory's own offsets
/// (x, y, z, α) from the robot's home, time_s its time, pose_count 4 — so that every reader
/// derives the same joints. The one encoding: the trajectory writes it, SetpointBuffer reads it.
void encode(const trajectory::CartesianSample& sample, msg::Setpoint& setpoint);
trajectory::CartesianSample decode(const msg::Setpoint& setpoint);

/// Cuts consecutive setpoints into msg::SetpointBatch samples at multiples of
/// MAX_SETPOINT_BATCH of their index: a batch ends at such a block's last index, at the run's
/// last setpoint (SETPOINT_FLAG_LAST) or when a setpoint does not follow the previous one (a
/// resume re-streams from its cycle). The same run so makes the same batches whatever its
/// timing, and a reader's history (counted in batches) keeps the same span of indices.
class SetpointBatcher {
 public:
  explicit SetpointBatcher(std::uint64_t robot_id);
  /// Adds `sp` to the open batch. If `sp` does not follow the open batch's last index, that batch
  /// is handed to `write` first; then, if `sp` ends a block or the run, the batch with `sp`.
  template <class Write>
  void add(const msg::Setpoint& sp, Write&& write) {
    if (count_ > 0 && sp.index() != next_index_) write(take());
    batch_.samples()[count_++] = sp;
    next_index_ = sp.index() + 1;
    if (next_index_ % msg::MAX_SETPOINT_BATCH == 0 || (sp.flags() & msg::SETPOINT_FLAG_LAST))
      write(take());
  }
  /// Whether setpoints were added and not yet handed over: the open batch's block is not done.
  bool has_open_batch() const { return count_ > 0; }

 private:
  const msg::SetpointBatch& take();
  msg::SetpointBatch batch_;
  std::uint32_t count_ = 0;
  std::uint64_t next_index_ = 0;
};

/// The setpoints of a run by index, as they arrive from the trajectory node (preallocated). A
/// reset re-times the reference from its resume cycle on (msg::Resume): a setpoint of a newer
/// segment replaces the one of its index, and after resume() an index from the resume cycle on
/// is held only once its setpoint of that segment is.
class SetpointBuffer {
 public:
  /// The setpoints of robot `robot_id` (another robot's are refused: never a reference).
  SetpointBuffer(int samples, std::uint64_t robot_id)
      : samples_(samples), robot_id_(robot_id), have_(samples, false) {}
  /// Takes every waiting batch from `reader` (an untaken one keeps the wait-set triggered);
  /// returns how many were refused (another robot's, or malformed).
  int take_all(runtime::Reader<msg::SetpointBatch>& reader);
  /// The setpoints of one batch; false if it is refused whole: another robot's, or a count
  /// outside 1 … MAX_SETPOINT_BATCH.
  bool add(const msg::SetpointBatch& batch);
  /// One setpoint; false if it is another robot's (refused).
  bool add(const msg::Setpoint& setpoint);
  bool has(long long k) const {
    return k >= 0 && k < samples_ && have_[k] &&
           (k < resume_from_ || segment_at_[k] >= resume_segment_);
  }
  /// Takes every waiting resume (msg::Resume) of this robot: from each one's cycle on, only
  /// setpoints of its segment (or newer) are references. Returns how many; `newest` the last.
  int take_resumes(runtime::Reader<msg::Resume>& reader, msg::Resume& newest);
  /// The segment of the setpoint held for k (has(k)).
  std::uint32_t segment(long long k) const { return segment_at_[k]; }
  /// Holds the trajectory's first window: `window` setpoints (fewer at the run's end) from the
  /// first it holds on, without a gap. A controller started with the cell holds 0 … window − 1,
  /// one joining later the streamed backlog (the topic's history is twice the window).
  bool holds_window(int window) const;
  const trajectory::CartesianSample& at(long long k) const { return samples_at_[k]; }

 private:
  int samples_;
  std::uint64_t robot_id_;
  std::vector<bool> have_;
  std::vector<std::uint32_t> segment_at_ = std::vector<std::uint32_t>(samples_, 0);
  std::uint32_t resume_segment_ = 0;
  long long resume_from_ = 0;
  std::vector<trajectory::CartesianSample> samples_at_ =
      std::vector<trajectory::CartesianSample>(samples_);
  msg::SetpointBatch batch_;  // where take_all takes each batch (no allocation per batch)
};

}  // namespace pkm::cell
