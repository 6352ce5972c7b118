#include "setpoint_stream.h"

#include <algorithm>

namespace pkm::cell {

void encode(const trajectory::CartesianSample& sample, msg::Setpoint& setpoint) {
  setpoint.time_s(sample.time_s);
  setpoint.pose_count(4);
  for (int a = 0; a < 4; ++a) {
    setpoint.xd()[a] = sample.position[a];
    setpoint.xd_dot()[a] = sample.velocity[a];
    setpoint.xd_ddot()[a] = sample.acceleration[a];
  }
}

trajectory::CartesianSample decode(const msg::Setpoint& setpoint) {
  trajectory::CartesianSample c;
  c.time_s = setpoint.time_s();
  for (int a = 0; a < 4; ++a) {
    c.position[a] = setpoint.xd()[a];
    c.velocity[a] = setpoint.xd_dot()[a];
    c.acceleration[a] = setpoint.xd_ddot()[a];
  }
  return c;
}

SetpointBatcher::SetpointBatcher(std::uint64_t robot_id) {
  batch_.robot_id(robot_id);
}

const msg::SetpointBatch& SetpointBatcher::take() {
  batch_.count(count_);
  count_ = 0;
  return batch_;
}

int SetpointBuffer::take_all(runtime::Reader<msg::SetpointBatch>& reader) {
  int refused = 0;
  while (reader.take(batch_)) refused += !add(batch_);
  return refused;
}

bool SetpointBuffer::add(const msg::SetpointBatch& batch) {
  if (batch.robot_id() != robot_id_ || batch.count() == 0 ||
      batch.count() > msg::MAX_SETPOINT_BATCH)
    return false;
  bool all_ours = true;
  for (std::uint32_t i = 0; i < batch.count(); ++i) all_ours = add(batch.samples()[i]) && all_ours;
  return all_ours;
}

bool SetpointBuffer::add(const msg::Setpoint& sp) {
  if (sp.robot_id() != robot_id_) return false;
  if (sp.index() >= static_cast<std::uint64_t>(samples_)) return true;
  // A re-sent setpoint of an older reference never replaces its re-timed one.
  if (have_[sp.index()] && sp.segment() < segment_at_[sp.index()]) return true;
  segment_at_[sp.index()] = sp.segment();
  samples_at_[sp.index()] = decode(sp);
  have_[sp.index()] = true;
  return true;
}

int SetpointBuffer::take_resumes(runtime::Reader<msg::Resume>& reader, msg::Resume& newest) {
  int taken = 0;
  for (msg::Resume r; reader.take(r);) {
    if (r.robot_id() != robot_id_) continue;
    resume_segment_ = r.segment();
    resume_from_ = static_cast<long long>(r.resume_seq());
    newest = r;
    ++taken;
  }
  return taken;
}

bool SetpointBuffer::holds_window(int window) const {
  int first = 0;
  while (first < samples_ && !have_[first]) ++first;
  if (first == samples_) return false;
  const int end = std::min(samples_, first + window);
  for (int k = first; k < end; ++k)
    if (!have_[k]) return false;
  return true;
}

}  // namespace pkm::cell
