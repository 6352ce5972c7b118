#pragma once
// A recording as a series of MCAP files, each complete and readable alone: when the file being
// written reaches the split policy's size or duration, it is finished (DataEnd, summary, Footer,
// magic) and the next one starts with the same Header, every Schema and every Channel again, under
// the same ids — so an all-day run is never one unbounded file, and any one file opens in Foxglove
// by itself. A latched channel's newest message (the state in force: which controller drives,
// the resume in force) is written again at the start of each new file, with its own times, so a
// file read alone still says it. Without a policy the series is one file at the given path, as
// McapWriter writes.
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "pkm/recording/mcap.h"

namespace pkm::recording {

/// When a split recording starts its next file; 0 = no bound of that kind.
struct SplitPolicy {
  std::uint64_t max_bytes = 0;  ///< a file ends with the message that reaches this size
  double max_seconds = 0;       ///< … or with the first message this long after its first one
  bool splits() const { return max_bytes > 0 || max_seconds > 0; }
};

class McapSeries {
 public:
  /// Split: files <stem>_0000<ext>, <stem>_0001<ext>, … beside `path`; else `path` itself.
  McapSeries(const std::filesystem::path& path, std::string profile, std::string library,
             SplitPolicy policy = {}, McapOptions options = {});
  ~McapSeries();
  McapSeries(const McapSeries&) = delete;
  McapSeries& operator=(const McapSeries&) = delete;

  std::uint16_t add_schema(const std::string& name, const std::string& encoding,
                           const std::string& data);
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic,
                            const std::string& message_encoding,
                            const std::map<std::string, std::string>& metadata = {});
  /// A Metadata record in this file and in every later one.
  void add_metadata(const std::string& name, const std::map<std::string, std::string>& values);
  /// Marks `channel_id` latched: its newest message starts every later file too.
  void latch(std::uint16_t channel_id);
  void write_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                     std::uint64_t publish_time_ns, const std::uint8_t* data, std::size_t size);
  void flush();
  /// Finishes the file being written (the series ends).
  void finish();
  /// Messages given to write_message (the latched ones written again not counted).
  std::uint64_t messages() const { return messages_; }
  /// Every file of the series, oldest first (the last one is being written until finish()).
  const std::vector<std::filesystem::path>& files() const { return files_; }

 private:
  struct Schema {
    std::string name, encoding, data;
  };
  struct Channel {
    std::uint16_t schema_id;
    std::string topic, encoding;
    std::map<std::string, std::string> metadata;
    bool latched = false;
    bool has_newest = false;  // latched: the newest message, written again in each new file
    std::uint32_t sequence = 0;
    std::uint64_t log_time_ns = 0, publish_time_ns = 0;
    std::vector<std::uint8_t> newest;
  };
  void start_file();
  bool file_is_full(std::uint64_t log_time_ns) const;

  std::filesystem::path path_;
  std::string profile_, library_;
  SplitPolicy policy_;
  McapOptions options_;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<std::pair<std::string, std::map<std::string, std::string>>> metadata_;
  std::vector<std::filesystem::path> files_;
  std::unique_ptr<McapWriter> file_;
  std::uint64_t messages_ = 0, file_messages_ = 0, first_log_time_ns_ = 0;
};

/// The files of a split recording at `path` (<stem>_NNNN<ext>, in order), or `path` itself when
/// there are none.
std::vector<std::filesystem::path> series_files(const std::filesystem::path& path);

}  // namespace pkm::recording
