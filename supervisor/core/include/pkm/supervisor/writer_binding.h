#pragma once
// Each controller id answers from one DDS writer only (issue 26): the supervisor's binding of the
// graph's controller ids to the writers their efforts come from, so that no other process steers
// the robot by writing efforts under the active controller's id — on a plain cell too, where DDS
// Security does not say who may write what.
//
// Before the run (the start gate) a writer binds the ids it writes; a second writer for a bound
// id is a conflict that keeps the cell from starting (the supervisor names both participants).
// Once running, an effort from a writer other than its id's is foreign: refused, on record. A
// writer that is gone (unmatched, its liveliness lost) frees its ids, so a controller restarted
// in its own new process is accepted again. What a plain cell still cannot tell: a process that
// writes under an id before the start and alone — that is what DDS Security's identities are for.
//
// Pure and RT: fixed storage for the graph's controllers, no allocation after construction.
#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

namespace pkm::supervisor {

class WriterBinding {
 public:
  /// The runtime's identity of a sample's writer (its DDS publication handle); 0: unknown.
  using Writer = std::uint64_t;
  enum class Verdict { kBound, kForeign };
  struct Conflict {
    int controller = -1;  ///< −1: none
    Writer first = 0, second = 0;
  };

  explicit WriterBinding(int controllers) : bound_(static_cast<std::size_t>(controllers), 0) {}

  /// RT. An effort of controller `c` from writer `w`: kBound when `w` is (or now becomes) the
  /// id's writer; kForeign when another writer holds it. Before start(), a foreign writer is
  /// also remembered as the gate's conflict (the first one).
  Verdict on_effort(int c, Writer w) noexcept {
    if (c < 0 || c >= static_cast<int>(bound_.size()) || w == 0) return Verdict::kForeign;
    if (!started_) note_seen(w);
    Writer& b = bound_[static_cast<std::size_t>(c)];
    if (b == 0 || b == w) {
      b = w;
      return Verdict::kBound;
    }
    if (!started_ && conflict_.controller < 0) conflict_ = {c, b, w};
    return Verdict::kForeign;
  }
  /// RT. Writer `w` is gone (unmatched, liveliness lost): the ids it held are free, and a gate
  /// conflict it was part of is over.
  void on_writer_gone(Writer w) noexcept {
    if (w == 0) return;
    for (Writer& b : bound_)
      if (b == w) b = 0;
    const auto end = seen_.begin() + seen_count_;
    if (const auto it = std::find(seen_.begin(), end, w); it != end) {
      *it = seen_[static_cast<std::size_t>(--seen_count_)];
    }
    if (conflict_.controller >= 0 && (conflict_.first == w || conflict_.second == w)) {
      const Writer other = conflict_.first == w ? conflict_.second : conflict_.first;
      const int c = conflict_.controller;
      conflict_ = {};
      if (!started_) bound_[static_cast<std::size_t>(c)] = other;  // the one left binds
    }
  }
  /// The start gate passed: from now on a second writer is refused, not a conflict.
  void start() noexcept { started_ = true; }
  bool started() const noexcept { return started_; }
  /// The gate's first conflict (two writers for one id), if any.
  const Conflict& conflict() const noexcept { return conflict_; }
  /// Distinct writers whose efforts came before start() (and are not gone): the gate holds the
  /// start until every matched writer has spoken.
  int writers_seen() const noexcept { return seen_count_; }
  /// The writer bound to controller `c` (0: none yet).
  Writer writer_of(int c) const noexcept { return bound_[static_cast<std::size_t>(c)]; }

 private:
  void note_seen(Writer w) noexcept {
    const auto end = seen_.begin() + seen_count_;
    if (std::find(seen_.begin(), end, w) == end && seen_count_ < static_cast<int>(seen_.size()))
      seen_[static_cast<std::size_t>(seen_count_++)] = w;
  }

  std::vector<Writer> bound_;
  std::array<Writer, 16> seen_{};  // more writers than that on one topic: counted as 16
  int seen_count_ = 0;
  Conflict conflict_;
  bool started_ = false;
};

}  // namespace pkm::supervisor
