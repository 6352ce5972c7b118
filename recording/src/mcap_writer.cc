#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "mcap_records.h"
#include "pkm/recording/mcap.h"

namespace pkm::recording {
using namespace detail;

McapWriter::McapWriter(const std::filesystem::path& path, const std::string& profile,
                       const std::string& library, McapOptions options)
    : options_(options) {
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_)
    throw std::runtime_error("cannot create recording " + path.string() + ": " +
                             std::strerror(errno));
  write(kMagic, sizeof kMagic);
  std::vector<std::uint8_t> b;
  put_string(b, profile);
  put_string(b, library);
  record(Opcode::kHeader, b);
  std::fflush(file_);
}

McapWriter::~McapWriter() {
  if (!finished_) finish();
  if (file_) std::fclose(file_);
}

void McapWriter::write(const std::uint8_t* data, std::size_t size) {
  if (size > 0) std::fwrite(data, 1, size, file_);
  bytes_ += size;
}

void McapWriter::record(Opcode op, const std::vector<std::uint8_t>& body) {
  std::vector<std::uint8_t> head;
  put_u8(head, static_cast<std::uint8_t>(op));
  put_u64(head, body.size());
  write(head.data(), head.size());
  write(body.data(), body.size());
}

std::uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding,
                                     const std::string& data) {
  const auto id = static_cast<std::uint16_t>(schemas_.size() + 1);
  std::vector<std::uint8_t> b;
  put_u16(b, id);
  put_string(b, name);
  put_string(b, encoding);
  put_string(b, data);  // uint32 length + bytes
  close_chunk();        // a stream reader meets it before any message that uses it
  record(Opcode::kSchema, b);
  schemas_.push_back(std::move(b));
  return id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, const std::string& topic,
                                      const std::string& message_encoding,
                                      const std::map<std::string, std::string>& metadata) {
  const auto id = static_cast<std::uint16_t>(channels_.size());
  std::vector<std::uint8_t> b;
  put_u16(b, id);
  put_u16(b, schema_id);
  put_string(b, topic);
  put_string(b, message_encoding);
  put_string_map(b, metadata);
  close_chunk();
  record(Opcode::kChannel, b);
  channels_.push_back(std::move(b));
  chunk_messages_.resize(channels_.size());
  return id;
}

void McapWriter::write_message(std::uint16_t channel_id, std::uint32_t sequence,
                               std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                               const std::uint8_t* data, std::size_t size) {
  if (channel_id >= channels_.size())
    throw std::logic_error("McapWriter: no channel " + std::to_string(channel_id));
  if (chunk_.empty()) {
    chunk_start_time_ = chunk_end_time_ = log_time_ns;
    chunk_opened_ = std::chrono::steady_clock::now();
  }
  chunk_start_time_ = std::min(chunk_start_time_, log_time_ns);
  chunk_end_time_ = std::max(chunk_end_time_, log_time_ns);
  chunk_messages_[channel_id].emplace_back(log_time_ns, chunk_.size());
  ++chunk_message_count_;
  body_.clear();
  put_u16(body_, channel_id);
  put_u32(body_, sequence);
  put_u64(body_, log_time_ns);
  put_u64(body_, publish_time_ns);
  body_.insert(body_.end(), data, data + size);  // the rest of the record
  put_record(chunk_, Opcode::kMessage, body_);

  auto& s = statistics_;
  if (s.message_count == 0) s.message_start_time = s.message_end_time = log_time_ns;
  s.message_start_time = std::min(s.message_start_time, log_time_ns);
  s.message_end_time = std::max(s.message_end_time, log_time_ns);
  ++s.message_count;
  ++s.channel_message_counts[channel_id];
  if (chunk_.size() >= options_.chunk_bytes) close_chunk();
}

void McapWriter::add_metadata(const std::string& name,
                              const std::map<std::string, std::string>& values) {
  std::vector<std::uint8_t> b;
  put_string(b, name);
  put_string_map(b, values);
  close_chunk();
  const std::uint64_t offset = bytes_;
  record(Opcode::kMetadata, b);
  std::vector<std::uint8_t> index;
  put_u64(index, offset);
  put_u64(index, bytes_ - offset);
  put_string(index, name);
  metadata_indexes_.push_back(std::move(index));
}

// The Chunk record, then a Message Index per channel in it (in channel order).
void McapWriter::close_chunk() {
  if (chunk_.empty()) return;
  McapChunkIndex index;
  index.message_start_time = chunk_start_time_;
  index.message_end_time = chunk_end_time_;
  index.chunk_start_offset = bytes_;
  index.uncompressed_size = chunk_.size();
  const bool zstd = options_.compression == Compression::kZstd;
  index.compression = zstd ? "zstd" : "";
  if (zstd) zstd_compress(chunk_, options_.zstd_level, compressed_);
  const auto& records = zstd ? compressed_ : chunk_;
  index.compressed_size = records.size();
  body_.clear();
  put_u64(body_, chunk_start_time_);
  put_u64(body_, chunk_end_time_);
  put_u64(body_, chunk_.size());
  put_u32(body_, crc32(chunk_.data(), chunk_.size()));
  put_string(body_, index.compression);
  put_u64(body_, records.size());
  body_.insert(body_.end(), records.begin(), records.end());
  record(Opcode::kChunk, body_);
  index.chunk_length = bytes_ - index.chunk_start_offset;
  const std::uint64_t indexes_start = bytes_;
  for (std::size_t channel = 0; channel < chunk_messages_.size(); ++channel) {
    auto& entries = chunk_messages_[channel];
    if (entries.empty()) continue;
    index.message_index_offsets[static_cast<std::uint16_t>(channel)] = bytes_;
    body_.clear();
    put_u16(body_, static_cast<std::uint16_t>(channel));
    put_u32(body_, static_cast<std::uint32_t>(entries.size() * 16));  // array: byte length
    for (const auto& [time, offset] : entries) {
      put_u64(body_, time);
      put_u64(body_, offset);
    }
    record(Opcode::kMessageIndex, body_);
    entries.clear();
  }
  index.message_index_length = bytes_ - indexes_start;
  chunk_indexes_.push_back(std::move(index));
  chunk_.clear();
  chunk_message_count_ = 0;
}

void McapWriter::flush() {
  if (!chunk_.empty() && std::chrono::steady_clock::now() - chunk_opened_ >= options_.chunk_age)
    close_chunk();
  std::fflush(file_);
}

namespace {

std::vector<std::uint8_t> statistics_body(const McapStatistics& s) {
  std::vector<std::uint8_t> b;
  put_u64(b, s.message_count);
  put_u16(b, s.schema_count);
  put_u32(b, s.channel_count);
  put_u32(b, s.attachment_count);
  put_u32(b, s.metadata_count);
  put_u32(b, s.chunk_count);
  put_u64(b, s.message_start_time);
  put_u64(b, s.message_end_time);
  put_u32(b, static_cast<std::uint32_t>(s.channel_message_counts.size() * 10));
  for (const auto& [channel, n] : s.channel_message_counts) {
    put_u16(b, channel);
    put_u64(b, n);
  }
  return b;
}

std::vector<std::uint8_t> chunk_index_body(const McapChunkIndex& i) {
  std::vector<std::uint8_t> b;
  put_u64(b, i.message_start_time);
  put_u64(b, i.message_end_time);
  put_u64(b, i.chunk_start_offset);
  put_u64(b, i.chunk_length);
  put_u32(b, static_cast<std::uint32_t>(i.message_index_offsets.size() * 10));
  for (const auto& [channel, offset] : i.message_index_offsets) {
    put_u16(b, channel);
    put_u64(b, offset);
  }
  put_u64(b, i.message_index_length);
  put_string(b, i.compression);
  put_u64(b, i.compressed_size);
  put_u64(b, i.uncompressed_size);
  return b;
}

}  // namespace

// The summary section as it follows DataEnd at offset bytes_: each group of records, a Summary
// Offset per group, and the Footer (its CRC over the summary and the Footer's first fields).
std::vector<std::uint8_t> McapWriter::summary() const {
  const std::uint64_t start = bytes_;
  std::vector<std::uint8_t> out, offsets;
  auto group = [&](Opcode op, const auto& bodies) {
    if (bodies.empty()) return;
    const std::uint64_t group_start = start + out.size();
    for (const auto& body : bodies) put_record(out, op, body);
    std::vector<std::uint8_t> b;
    put_u8(b, static_cast<std::uint8_t>(op));
    put_u64(b, group_start);
    put_u64(b, start + out.size() - group_start);
    put_record(offsets, Opcode::kSummaryOffset, b);
  };
  McapStatistics s = statistics_;
  s.schema_count = static_cast<std::uint16_t>(schemas_.size());
  s.channel_count = static_cast<std::uint32_t>(channels_.size());
  s.chunk_count = static_cast<std::uint32_t>(chunk_indexes_.size());
  s.metadata_count = static_cast<std::uint32_t>(metadata_indexes_.size());
  std::vector<std::vector<std::uint8_t>> chunk_bodies;
  for (const auto& i : chunk_indexes_) chunk_bodies.push_back(chunk_index_body(i));
  group(Opcode::kSchema, schemas_);
  group(Opcode::kChannel, channels_);
  group(Opcode::kStatistics, std::vector<std::vector<std::uint8_t>>{statistics_body(s)});
  group(Opcode::kChunkIndex, chunk_bodies);
  group(Opcode::kMetadataIndex, metadata_indexes_);
  const std::uint64_t offsets_start = start + out.size();
  out.insert(out.end(), offsets.begin(), offsets.end());
  put_u8(out, static_cast<std::uint8_t>(Opcode::kFooter));
  put_u64(out, kFooterBody);
  put_u64(out, start);
  put_u64(out, offsets_start);
  put_u32(out, crc32(out.data(), out.size()));
  return out;
}

void McapWriter::finish() {
  if (finished_) return;
  close_chunk();
  std::vector<std::uint8_t> b;
  put_u32(b, 0);  // data section CRC not computed (0: "not available")
  record(Opcode::kDataEnd, b);
  const auto summary_bytes = summary();
  write(summary_bytes.data(), summary_bytes.size());
  write(kMagic, sizeof kMagic);
  std::fflush(file_);
  finished_ = true;
}

}  // namespace pkm::recording
