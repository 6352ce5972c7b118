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

SetpointBuffer::SetpointBuffer(long long samples, std::uint64_t robot_id)
    : samples_(samples), robot_id_(robot_id), ring_(kSetpointRing) {}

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
  const auto index = static_cast<long long>(sp.index());
  if (sp.index() >= static_cast<std::uint64_t>(samples_)) return true;
  Slot& s = slot(index);
  if (s.index > index) return true;  // stale: the slot already holds a newer index
  // A re-sent setpoint of an older reference never replaces its re-timed one.
  if (s.index == index && sp.segment() < s.segment) return true;
  s.index = index;
  s.segment = sp.segment();
  s.sample = decode(sp);
  if (first_ < 0 || index < first_) first_ = index;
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
  if (first_ < 0) return false;
  const long long end = std::min(samples_, first_ + std::min(window, kSetpointRing));
  for (long long k = first_; k < end; ++k)
    if (slot(k).index != k) return false;
  return true;
}

}  // namespace pkm::cell
