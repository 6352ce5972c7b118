#include "pkm/controllers/hand_over.h"

#include <cmath>

namespace pkm::controllers {

HandOver::HandOver(int n, double time_constant_s)
    : n_(n), tau_(time_constant_s), applied_(JointVector::Zero(n)), offset_(JointVector::Zero(n)) {}

void HandOver::start(const JointVector& applied) noexcept {
  if (tau_ <= 0 || applied.size() != n_ || !applied.allFinite()) return;
  applied_ = applied;
  pending_ = true;
}

void HandOver::apply(double dt, JointVector& effort) noexcept {
  if (tau_ <= 0 || effort.size() != n_) return;
  if (pending_) {  // the first effort after a hand-over is the applied one, exactly
    offset_ = applied_ - effort;
    pending_ = false;
  } else {
    offset_ *= std::exp(-dt / tau_);
  }
  effort += offset_;
}

void HandOver::reset() noexcept {
  pending_ = false;
  offset_.setZero(n_);
}

}  // namespace pkm::controllers
