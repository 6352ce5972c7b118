#pragma once
// The samples a reader was handed twice. Cyclone DDS 0.10 can deliver one sample of a
// transient-local writer twice to a reader that matches while the writer is streaming: its
// history and its live samples overlap (seen once in a composed cell: one setpoint batch
// recorded twice, the live copy out of order, then the historical one in its place; LIMITS.md;
// cf. Cyclone issue #146). A second delivery is the same writer's same bytes; a writer of the
// cell never writes the same bytes twice on such a topic (a setpoint batch carries its segment
// and indices, an event or status its stamp). Pure: the recorder keeps the first copy.
#include <cstddef>
#include <cstdint>
#include <unordered_set>
#include <vector>

namespace pkm::cell {

class RedeliveryFilter {
 public:
  /// Remembers the last `remembered` samples (> 0): a repeat further back than that passes.
  explicit RedeliveryFilter(std::size_t remembered);
  /// True unless `writer` already delivered these bytes among the samples remembered.
  bool first_delivery(std::uint64_t writer, const std::uint8_t* data, std::size_t size);
  /// The repeats refused so far.
  long long repeats() const { return repeats_; }

 private:
  std::vector<std::uint64_t> ring_;  // fingerprints, oldest at next_ once full
  std::size_t next_ = 0, held_ = 0;
  std::unordered_set<std::uint64_t> seen_;
  long long repeats_ = 0;
};

}  // namespace pkm::cell
