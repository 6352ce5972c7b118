#include "pkm/trajectory/repeated.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "sample_time.h"

namespace pkm::trajectory {
namespace {

// A request this close to a whole number of repetitions is that number: 1.2 / 0.4 is not
// exactly 3 in binary floating point, and a fourth repetition would surprise the caller.
constexpr double kWholeRepetitionSlack = 1e-9;
constexpr double kMaxRepetitions = 1e9;

bool within_tolerance(const Xyza& value) {
  return value.cwiseAbs().maxCoeff() <= Repeated::kClosureTolerance;
}

// The repetition is seamless only if the base ends where it starts, at rest.
void check_closed_at_rest(const Trajectory& base) {
  const CartesianSample first = base.sample(0.0);
  const CartesianSample last = base.sample(base.duration_s());
  const char* problem = nullptr;
  if (!within_tolerance(last.position - first.position)) {
    problem = "does not end where it starts";
  } else if (!within_tolerance(first.velocity) || !within_tolerance(first.acceleration)) {
    problem = "does not start at rest";
  } else if (!within_tolerance(last.velocity) || !within_tolerance(last.acceleration)) {
    problem = "does not end at rest";
  }
  if (problem != nullptr) {
    std::ostringstream message;
    message << "Repeated: base trajectory \"" << base.name() << "\" " << problem << " (tolerance "
            << Repeated::kClosureTolerance << "): start position " << first.position.transpose()
            << ", end position " << last.position.transpose() << ", start velocity "
            << first.velocity.transpose() << ", end velocity " << last.velocity.transpose();
    throw std::invalid_argument(message.str());
  }
}

std::size_t repetitions_covering(double min_total_duration_s, double base_duration_s) {
  const double ratio = min_total_duration_s / base_duration_s;
  if (ratio > kMaxRepetitions) {
    std::ostringstream message;
    message << "Repeated: " << min_total_duration_s << " s of a " << base_duration_s
            << " s trajectory needs more than " << kMaxRepetitions << " repetitions";
    throw std::invalid_argument(message.str());
  }
  double whole = std::ceil(ratio);
  if (whole - ratio > 1.0 - kWholeRepetitionSlack) whole -= 1.0;  // ratio just above a whole
  return static_cast<std::size_t>(std::max(1.0, whole));
}

}  // namespace

Repeated::Repeated(std::unique_ptr<Trajectory> base, double min_total_duration_s)
    : base_(std::move(base)) {
  if (base_ == nullptr) throw std::invalid_argument("Repeated: base trajectory is null");
  base_duration_s_ = base_->duration_s();
  if (!(base_duration_s_ > 0.0) || !std::isfinite(base_duration_s_)) {
    std::ostringstream message;
    message << "Repeated: base trajectory \"" << base_->name()
            << "\" must have a duration > 0 and finite, got " << base_duration_s_;
    throw std::invalid_argument(message.str());
  }
  if (!(min_total_duration_s >= 0.0) || !std::isfinite(min_total_duration_s)) {
    std::ostringstream message;
    message << "Repeated: min_total_duration_s must be >= 0 and finite, got "
            << min_total_duration_s;
    throw std::invalid_argument(message.str());
  }
  check_closed_at_rest(*base_);
  repetitions_ = repetitions_covering(min_total_duration_s, base_duration_s_);
  duration_s_ = static_cast<double>(repetitions_) * base_duration_s_;
  name_ = std::string(base_->name()) + " x" + std::to_string(repetitions_);
}

CartesianSample Repeated::sample(double time_s) const noexcept {
  const double t = internal::clamp_to_duration(time_s, duration_s_);
  // The last repetition owns t = duration (so the end is the base's end, at rest).
  const double repetition =
      std::min(std::floor(t / base_duration_s_), static_cast<double>(repetitions_ - 1));
  CartesianSample out = base_->sample(t - repetition * base_duration_s_);
  out.time_s = time_s;
  return out;
}

}  // namespace pkm::trajectory
