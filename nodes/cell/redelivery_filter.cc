#include "redelivery_filter.h"

#include <functional>
#include <stdexcept>
#include <string_view>

namespace pkm::cell {
namespace {
// A 64-bit fingerprint of (writer, bytes): two different samples share one with probability
// 2^-64 per pair, and then the later one would be taken for a repeat.
std::uint64_t fingerprint(std::uint64_t writer, const std::uint8_t* data, std::size_t size) {
  const std::uint64_t bytes =
      std::hash<std::string_view>{}(std::string_view(reinterpret_cast<const char*>(data), size));
  return bytes ^ (writer * 0x9E3779B97F4A7C15ull + (bytes << 6) + (bytes >> 2));
}
}  // namespace

RedeliveryFilter::RedeliveryFilter(std::size_t remembered) : ring_(remembered) {
  if (remembered == 0) throw std::invalid_argument("RedeliveryFilter: remembers no sample");
  seen_.reserve(remembered);
}

bool RedeliveryFilter::first_delivery(std::uint64_t writer, const std::uint8_t* data,
                                      std::size_t size) {
  const std::uint64_t f = fingerprint(writer, data, size);
  if (seen_.count(f)) {
    ++repeats_;
    return false;
  }
  if (held_ == ring_.size())
    seen_.erase(ring_[next_]);  // forget the oldest
  else
    ++held_;
  ring_[next_] = f;
  next_ = (next_ + 1) % ring_.size();
  seen_.insert(f);
  return true;
}

}  // namespace pkm::cell
