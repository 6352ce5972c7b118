#pragma once
// How long the active controller went without answering while a standby answered: the quantity
// the realtime failover decides on (supervisor_core.h), measured on every run so that its default
// rests on this host's figures, not on a guess. A silence episode is a run of supervisor steps in
// which the active controller's newest answer is at least two states behind the newest state
// (one behind is the normal wait for the current state's answer) and some standby's newest answer
// is fresher; its length is the most states it fell behind. Episodes in the first
// `startup_cycles` of the clocked run are counted apart: start-up (discovery completing, caches
// cold) and steady running are different populations. RT: fixed arrays, no allocation.
#include <array>
#include <cstddef>

namespace pkm::supervisor {

class SilenceHistogram {
 public:
  /// Episode lengths are counted as "at least kBounds[i] states".
  static constexpr std::array<long long, 8> kBounds = {2, 3, 5, 10, 20, 50, 100, 200};
  struct Population {
    long long episodes = 0;
    long long longest = 0, longest_at = -1;  ///< its length and the state it began after
    std::array<long long, kBounds.size()> at_least{};
  };

  explicit SilenceHistogram(long long startup_cycles = 0) noexcept : startup_(startup_cycles) {}

  /// One supervisor step at state `seq`: the active controller is `behind` states behind it, and
  /// a standby answers fresher states than the active (`standby_fresher`).
  void observe(long long seq, long long behind, bool standby_fresher) noexcept {
    if (behind >= 2 && standby_fresher) {
      if (peak_ == 0) began_ = seq - behind;
      if (behind > peak_) peak_ = behind;
      return;
    }
    close();
  }
  /// Ends an open episode (the run's end).
  void close() noexcept {
    if (peak_ == 0) return;
    Population& p = began_ < startup_ ? startup_population_ : steady_population_;
    ++p.episodes;
    if (peak_ > p.longest) {
      p.longest = peak_;
      p.longest_at = began_;
    }
    for (std::size_t i = 0; i < kBounds.size(); ++i) p.at_least[i] += peak_ >= kBounds[i];
    peak_ = 0;
  }
  const Population& startup() const noexcept { return startup_population_; }
  const Population& steady() const noexcept { return steady_population_; }
  long long startup_cycles() const noexcept { return startup_; }

 private:
  long long startup_;
  long long peak_ = 0, began_ = 0;
  Population startup_population_, steady_population_;
};

}  // namespace pkm::supervisor
