#pragma once
// Every topic of the cell (runtime::for_each_cell_topic, the one topic table) into one MCAP
// recording (a file, or a series of files split by size or time: recording::McapSeries):
// message encoding "cdr" (the bytes DDS carries), the IDL text as the "omgidl" schema. One
// channel per topic, each taken the same way — the logger's loop and its final drain cannot
// forget one. Not real-time: the logger's thread only.
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "pkm/recording/mcap_series.h"
#include "pkm/runtime/endpoint.h"
#include "pkm/runtime/node_loop.h"
#include "pkm/runtime/participant.h"

namespace pkm::cell {

class Recorder {
 public:
  /// A reader per topic (deep: a recorder must not drop samples) and a channel per topic in
  /// `writer`. The readers never wake `loop` (taken in batches when it wakes, every 20 ms): a
  /// recorder adds no context switch per sample to a loop sharing its CPUs.
  Recorder(runtime::Participant& participant, runtime::NodeLoop& loop,
           recording::McapSeries& writer);
  ~Recorder();
  /// Takes every waiting sample of every topic and writes it; returns how many.
  std::size_t take_all();
  /// The writers matched by the reader of `topic` (a topic of the table).
  int matched(std::string_view topic) const;
  /// The newest state's seq (−1: none yet) and the seqs missing between the states taken.
  long long last_state() const { return last_state_; }
  long long state_gaps() const { return state_gaps_; }
  /// The samples not recorded because their writer had delivered them already (a transient-local
  /// topic's history overlapping its live samples: redelivery_filter.h).
  long long repeats_dropped() const;

 private:
  struct Channel;
  template <class Msg>
  struct TopicChannel;
  void note_state(long long seq);
  recording::McapSeries& writer_;
  std::vector<std::unique_ptr<Channel>> channels_;
  std::vector<std::uint8_t> bytes_;
  long long last_state_ = -1, state_gaps_ = 0;
};

}  // namespace pkm::cell
