#pragma once
// MCAP (mcap.dev, format version 0): a writer of indexed, compressed files and a reader.
//
// The writer writes what an indexed reader (Foxglove, Lichtblick, the mcap CLI) seeks in, as the
// MCAP specification lays it out: the Header, every Schema and Channel, then the messages in
// Chunk records (zstd through libzstd, or uncompressed), each chunk followed by one Message
// Index record per channel in it; at the end DataEnd, the summary section (every Schema and
// Channel again, Statistics, one Chunk Index per chunk), its Summary Offset records and the
// Footer pointing at both. Schemas and channels come before the first chunk, so a stream reader
// needs no summary.
//
// A chunk closes when it holds `chunk_bytes` or, at a flush(), when it is `chunk_age` old: a
// killed writer loses its open chunk only (at most `chunk_age` plus one flush period of
// messages), and the file reads up to its last complete chunk; recover() writes the summary
// for such a file. Messages carry their DDS CDR bytes as is (message encoding "cdr", schema
// encoding "omgidl").
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace pkm::recording {

enum class Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

enum class Compression { kNone, kZstd };

struct McapOptions {
  Compression compression = Compression::kZstd;
  std::size_t chunk_bytes = 1u << 20;        ///< uncompressed bytes at which a chunk closes
  std::chrono::milliseconds chunk_age{500};  ///< flush() closes an open chunk this old
  /// 1, not zstd's default 3: on a recording of exp8 (10 kHz, ≈ 19 MB/s of CDR) level 1
  /// compresses at 595 MB/s to 1/2.44, level 3 at 288 MB/s to 1/2.63 (`zstd -b1 -e3` here): half
  /// the logger's CPU per cycle for files 8 % larger.
  int zstd_level = 1;
};

/// One Chunk Index record: where a chunk is and what it holds.
struct McapChunkIndex {
  std::uint64_t message_start_time = 0, message_end_time = 0;
  std::uint64_t chunk_start_offset = 0, chunk_length = 0;
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;  ///< channel → file offset
  std::uint64_t message_index_length = 0;
  std::string compression;
  std::uint64_t compressed_size = 0, uncompressed_size = 0;
};

/// The Statistics record.
struct McapStatistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0, attachment_count = 0, metadata_count = 0, chunk_count = 0;
  std::uint64_t message_start_time = 0, message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

class McapWriter {
 public:
  /// Creates the file and writes the magic and Header; throws std::runtime_error on I/O errors.
  McapWriter(const std::filesystem::path& path, const std::string& profile,
             const std::string& library, McapOptions options = {});
  ~McapWriter();                           // finish() if not done
  McapWriter(const McapWriter&) = delete;  // owns the file
  McapWriter& operator=(const McapWriter&) = delete;

  /// Ids in order from 1 (schemas) and 0 (channels).
  std::uint16_t add_schema(const std::string& name, const std::string& encoding,
                           const std::string& data);
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic,
                            const std::string& message_encoding,
                            const std::map<std::string, std::string>& metadata = {});
  void write_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                     std::uint64_t publish_time_ns, const std::uint8_t* data, std::size_t size);
  /// A Metadata record (what the run was: the graph, the version), indexed in the summary.
  void add_metadata(const std::string& name, const std::map<std::string, std::string>& values);
  /// Closes the open chunk if it is `chunk_age` old, and hands what was written to the OS (a
  /// killed process then loses nothing but the open chunk).
  void flush();
  /// The open chunk, DataEnd, the summary, Footer and closing magic.
  void finish();
  std::uint64_t messages() const { return statistics_.message_count; }
  /// Bytes of the file so far, the open chunk counted uncompressed with its index entries.
  std::uint64_t bytes() const { return bytes_ + chunk_.size() + 16 * chunk_message_count_; }
  std::uint64_t chunks() const { return chunk_indexes_.size(); }

 private:
  void write(const std::uint8_t* data, std::size_t size);
  void record(Opcode op, const std::vector<std::uint8_t>& body);
  void close_chunk();
  std::vector<std::uint8_t> summary() const;

  std::FILE* file_ = nullptr;
  McapOptions options_;
  std::uint64_t bytes_ = 0;
  bool finished_ = false;
  std::vector<std::vector<std::uint8_t>> schemas_, channels_;  // record bodies, for the summary
  std::vector<std::vector<std::uint8_t>> metadata_indexes_;
  McapStatistics statistics_;
  std::vector<McapChunkIndex> chunk_indexes_;
  // The open chunk: its records, and per channel (log time, offset in the records).
  std::vector<std::uint8_t> chunk_, compressed_, body_;
  std::vector<std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_messages_;
  std::uint64_t chunk_start_time_ = 0, chunk_end_time_ = 0, chunk_message_count_ = 0;
  std::chrono::steady_clock::time_point chunk_opened_;
};

struct McapMessage {
  std::uint16_t channel_id;
  std::uint32_t sequence;
  std::uint64_t log_time_ns, publish_time_ns;
  std::vector<std::uint8_t> data;
};
struct McapChannel {
  std::uint16_t id, schema_id;
  std::string topic, message_encoding;
  std::map<std::string, std::string> metadata;
};
struct McapSchema {
  std::uint16_t id;
  std::string name, encoding, data;
};
struct McapMetadata {
  std::string name;
  std::map<std::string, std::string> values;
};

/// What a file holds, read from the start record by record (chunks decompressed), as a stream
/// reader does.
struct McapContents {
  bool leading_magic = false;   ///< starts with the MCAP magic
  bool complete = false;        ///< DataEnd, Footer and closing magic present
  bool truncated_tail = false;  ///< the file ends inside a record (a crash): ignored
  std::string profile, library;
  std::vector<McapSchema> schemas;  ///< of the data section (the summary's copies not repeated)
  std::vector<McapChannel> channels;
  std::vector<McapMessage> messages;
  std::vector<McapMetadata> metadata;
  std::size_t chunks = 0;
  std::vector<std::string> compressions;  ///< of the chunks, each once ("" = uncompressed)
  bool has_summary = false;               ///< a Statistics record in the summary
  McapStatistics statistics;
  std::vector<McapChunkIndex> chunk_indexes;
  std::uint64_t valid_bytes = 0;  ///< up to the end of the last complete record
  std::string error;              ///< non-empty when a complete record is malformed
};
McapContents read_mcap(const std::filesystem::path& path);

/// What an indexed reader finds, read as it reads: the Footer, the summary it points at, each
/// chunk through its Chunk Index, each message through its Message Index.
struct McapIndexCheck {
  bool ok = false;
  std::string error;  ///< what does not agree, when !ok
  std::uint64_t chunks = 0, messages = 0;
  bool log_times_in_order = true;  ///< over the messages in the index's order
};
McapIndexCheck check_index(const std::filesystem::path& path);

/// Writes `out` from what `in` holds up to its last complete record — every schema, channel and
/// message, in chunks with their indexes and a summary — for a file whose writer was killed
/// before its summary. `in` and `out` may be the same path (replaced when done). Throws
/// std::runtime_error when `in` is no MCAP file or a record in it is malformed.
struct McapRecovery {
  std::uint64_t messages = 0, chunks = 0;
  std::uint64_t dropped_bytes = 0;  ///< of a record cut off at the end
  bool was_complete = false;
};
McapRecovery recover(const std::filesystem::path& in, const std::filesystem::path& out,
                     McapOptions options = {});

}  // namespace pkm::recording
