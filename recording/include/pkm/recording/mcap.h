#pragma once
// A minimal MCAP (mcap.dev, format version 0) writer and reader: unchunked files — Header,
// Schema, Channel and Message records, then DataEnd, an empty-summary Footer and the closing
// magic. Enough for Foxglove/Lichtblick and the mcap CLI, and simple enough that a file cut off
// by a crash keeps every complete record readable (the reader stops at the first partial one).
// Messages carry their DDS CDR bytes as is (message encoding "cdr", schema encoding "omgidl").
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace pkm::recording {

enum class Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kDataEnd = 0x0F,
};

class McapWriter {
 public:
  /// Creates the file and writes the magic and Header; throws std::runtime_error on I/O errors.
  McapWriter(const std::filesystem::path& path, const std::string& profile,
             const std::string& library);
  ~McapWriter();                           // finish() if not done
  McapWriter(const McapWriter&) = delete;  // owns the file
  McapWriter& operator=(const McapWriter&) = delete;

  std::uint16_t add_schema(const std::string& name, const std::string& encoding,
                           const std::string& data);
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic,
                            const std::string& message_encoding,
                            const std::map<std::string, std::string>& metadata = {});
  void write_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                     std::uint64_t publish_time_ns, const std::uint8_t* data, std::size_t size);
  /// Hands buffered records to the OS (a killed process then loses nothing already written).
  void flush();
  /// DataEnd, Footer and closing magic.
  void finish();
  std::uint64_t messages() const { return messages_; }
  /// Bytes written to the file so far (buffered ones included).
  std::uint64_t bytes() const { return bytes_; }

 private:
  void record(Opcode op, const std::vector<std::uint8_t>& body);
  std::FILE* file_ = nullptr;
  std::uint16_t next_schema_ = 1, next_channel_ = 0;
  std::uint64_t messages_ = 0, bytes_ = 0;
  bool finished_ = false;
  std::vector<std::uint8_t> body_;  // reused record buffer
};

struct McapRecord {
  Opcode opcode;
  std::vector<std::uint8_t> body;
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
};
struct McapSchema {
  std::uint16_t id;
  std::string name, encoding, data;
};

/// What a file holds, read record by record.
struct McapContents {
  bool leading_magic = false;   ///< starts with the MCAP magic
  bool complete = false;        ///< DataEnd, Footer and closing magic present
  bool truncated_tail = false;  ///< the file ends inside a record (a crash): ignored
  std::string profile, library;
  std::vector<McapSchema> schemas;
  std::vector<McapChannel> channels;
  std::vector<McapMessage> messages;
  std::string error;  ///< non-empty when a complete record is malformed
};
McapContents read_mcap(const std::filesystem::path& path);

}  // namespace pkm::recording
