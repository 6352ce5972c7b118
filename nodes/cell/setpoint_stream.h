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

/// How many consecutive setpoints a SetpointBuffer holds: the newest kSetpointRing indices.
/// More than a reader ever needs at once — the trajectory streams at most a window
/// (runtime::kSetpointWindow) ahead of the plant, and a late joiner gets the topic's history,
/// two windows — so memory stays the same however long the run (a cell that stays up all day).
inline constexpr int kSetpointRing = 4096;
static_assert((kSetpointRing & (kSetpointRing - 1)) == 0, "a power of two: k & (size − 1)");

/// The setpoints of a run by index, as they arrive from the trajectory node, in a ring of the
/// newest kSetpointRing (preallocated). A reset re-times the reference from its resume cycle on
/// (msg::Resume): a setpoint of a newer segment replaces the one of its index, and after
/// resume() an index from the resume cycle on is held only once its setpoint of that segment
/// is. An index older than the one its slot holds is stale and never replaces it.
class SetpointBuffer {
 public:
  /// The setpoints of robot `robot_id` (another robot's are refused: never a reference), of a
  /// run of `samples` cycles (indices from `samples` on are ignored).
  SetpointBuffer(long long samples, std::uint64_t robot_id);
  /// Takes every waiting batch from `reader` (an untaken one keeps the wait-set triggered);
  /// returns how many were refused (another robot's, or malformed).
  int take_all(runtime::Reader<msg::SetpointBatch>& reader);
  /// The setpoints of one batch; false if it is refused whole: another robot's, or a count
  /// outside 1 … MAX_SETPOINT_BATCH.
  bool add(const msg::SetpointBatch& batch);
  /// One setpoint; false if it is another robot's (refused).
  bool add(const msg::Setpoint& setpoint);
  bool has(long long k) const {
    if (k < 0 || k >= samples_) return false;
    const Slot& s = slot(k);
    return s.index == k && (k < resume_from_ || s.segment >= resume_segment_);
  }
  /// Takes every waiting resume (msg::Resume) of this robot: from each one's cycle on, only
  /// setpoints of its segment (or newer) are references. Returns how many; `newest` the last.
  int take_resumes(runtime::Reader<msg::Resume>& reader, msg::Resume& newest);
  /// The segment of the setpoint held for k (has(k)).
  std::uint32_t segment(long long k) const { return slot(k).segment; }
  /// Holds the trajectory's first window: `window` (≤ kSetpointRing) setpoints (fewer at the
  /// run's end) from the first it holds on, without a gap. A controller started with the cell
  /// holds 0 … window − 1, one joining later the streamed backlog (the topic's history is twice
  /// the window).
  bool holds_window(int window) const;
  /// The setpoint held for k (has(k)).
  const trajectory::CartesianSample& at(long long k) const { return slot(k).sample; }

 private:
  struct Slot {
    long long index = -1;
    std::uint32_t segment = 0;
    trajectory::CartesianSample sample;
  };
  const Slot& slot(long long k) const { return ring_[static_cast<std::size_t>(k) & kMask]; }
  Slot& slot(long long k) { return ring_[static_cast<std::size_t>(k) & kMask]; }
  static constexpr std::size_t kMask = kSetpointRing - 1;

  long long samples_;
  std::uint64_t robot_id_;
  std::vector<Slot> ring_;
  long long first_ = -1;  // the lowest index ever held
  std::uint32_t resume_segment_ = 0;
  long long resume_from_ = 0;
  msg::SetpointBatch batch_;  // where take_all takes each batch (no allocation per batch)
};

}  // namespace pkm::cell
