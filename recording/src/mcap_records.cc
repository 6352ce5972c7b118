#include "mcap_records.h"

#include <stdexcept>

#include <zlib.h>
#include <zstd.h>

namespace pkm::recording::detail {

void put_u8(std::vector<std::uint8_t>& b, std::uint8_t v) {
  b.push_back(v);
}
void put_u16(std::vector<std::uint8_t>& b, std::uint16_t v) {
  for (int i = 0; i < 2; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put_u32(std::vector<std::uint8_t>& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put_u64(std::vector<std::uint8_t>& b, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put_string(std::vector<std::uint8_t>& b, const std::string& s) {
  put_u32(b, static_cast<std::uint32_t>(s.size()));
  b.insert(b.end(), s.begin(), s.end());
}
void put_string_map(std::vector<std::uint8_t>& b, const std::map<std::string, std::string>& m) {
  std::vector<std::uint8_t> entries;
  for (const auto& [k, v] : m) {
    put_string(entries, k);
    put_string(entries, v);
  }
  put_u32(b, static_cast<std::uint32_t>(entries.size()));  // a map: byte length, then entries
  b.insert(b.end(), entries.begin(), entries.end());
}
void put_record(std::vector<std::uint8_t>& b, Opcode op, const std::vector<std::uint8_t>& body) {
  put_u8(b, static_cast<std::uint8_t>(op));
  put_u64(b, body.size());
  b.insert(b.end(), body.begin(), body.end());
}

std::string Cursor::string() {
  const auto n = get<std::uint32_t>();
  const auto* s = bytes(n);
  return s ? std::string(reinterpret_cast<const char*>(s), n) : std::string();
}

std::map<std::string, std::string> Cursor::string_map() {
  std::map<std::string, std::string> m;
  const auto n = get<std::uint32_t>();
  const auto* start = bytes(n);
  if (!start) return m;
  Cursor entries{start, start + n};
  while (entries.ok && entries.p < entries.end) {
    auto k = entries.string();
    m[std::move(k)] = entries.string();
  }
  ok = entries.ok;
  return m;
}

std::map<std::uint16_t, std::uint64_t> Cursor::id_map() {
  std::map<std::uint16_t, std::uint64_t> m;
  const auto n = get<std::uint32_t>();
  const auto* start = bytes(n);
  if (!start) return m;
  Cursor entries{start, start + n};
  while (entries.ok && entries.p < entries.end) {
    const auto k = entries.get<std::uint16_t>();
    m[k] = entries.get<std::uint64_t>();
  }
  ok = entries.ok;
  return m;
}

const std::uint8_t* Cursor::bytes(std::uint64_t n) {
  if (!ok || static_cast<std::uint64_t>(end - p) < n) {
    ok = false;
    return nullptr;
  }
  const auto* start = p;
  p += n;
  return start;
}

std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc) {
  return static_cast<std::uint32_t>(::crc32_z(crc, data, size));
}

void zstd_compress(const std::vector<std::uint8_t>& in, int level, std::vector<std::uint8_t>& out) {
  out.resize(ZSTD_compressBound(in.size()));
  const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), level);
  if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
  out.resize(n);
}

bool zstd_decompress(const std::uint8_t* in, std::size_t in_size, std::size_t size,
                     std::vector<std::uint8_t>& out) {
  out.resize(size);
  const std::size_t n = ZSTD_decompress(out.data(), out.size(), in, in_size);
  return !ZSTD_isError(n) && n == size;
}

Chunk parse_chunk(Cursor& c) {
  Chunk k;
  k.start_time = c.get<std::uint64_t>();
  k.end_time = c.get<std::uint64_t>();
  k.uncompressed_size = c.get<std::uint64_t>();
  k.crc = c.get<std::uint32_t>();
  k.compression = c.string();
  k.records_size = c.get<std::uint64_t>();
  k.records = c.bytes(k.records_size);
  return k;
}

std::string unpack(const Chunk& k, std::vector<std::uint8_t>& out) {
  if (k.compression == "zstd") {
    if (!zstd_decompress(k.records, k.records_size, k.uncompressed_size, out))
      return "a zstd chunk does not decompress to its uncompressed_size";
  } else if (k.compression.empty()) {
    if (k.records_size != k.uncompressed_size) return "an uncompressed chunk's sizes differ";
    out.assign(k.records, k.records + k.records_size);
  } else {
    return "a chunk compressed with '" + k.compression + "', which this reader does not read";
  }
  if (k.crc != 0 && crc32(out.data(), out.size()) != k.crc) return "a chunk's CRC does not match";
  return {};
}

McapChunkIndex parse_chunk_index(Cursor& c) {
  McapChunkIndex i;
  i.message_start_time = c.get<std::uint64_t>();
  i.message_end_time = c.get<std::uint64_t>();
  i.chunk_start_offset = c.get<std::uint64_t>();
  i.chunk_length = c.get<std::uint64_t>();
  i.message_index_offsets = c.id_map();
  i.message_index_length = c.get<std::uint64_t>();
  i.compression = c.string();
  i.compressed_size = c.get<std::uint64_t>();
  i.uncompressed_size = c.get<std::uint64_t>();
  return i;
}

McapStatistics parse_statistics(Cursor& c) {
  McapStatistics s;
  s.message_count = c.get<std::uint64_t>();
  s.schema_count = c.get<std::uint16_t>();
  s.channel_count = c.get<std::uint32_t>();
  s.attachment_count = c.get<std::uint32_t>();
  s.metadata_count = c.get<std::uint32_t>();
  s.chunk_count = c.get<std::uint32_t>();
  s.message_start_time = c.get<std::uint64_t>();
  s.message_end_time = c.get<std::uint64_t>();
  s.channel_message_counts = c.id_map();
  return s;
}

}  // namespace pkm::recording::detail
