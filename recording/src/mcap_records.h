#pragma once
// The MCAP record encoding the writer, the reader and recover() share: little-endian integers,
// uint32-length-prefixed strings and maps, a cursor that reads them without running past its
// end, CRC-32 (zlib's: the one MCAP names) and zstd.
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "pkm/recording/mcap.h"

namespace pkm::recording::detail {

inline constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};
inline constexpr std::size_t kRecordHead = 9;   // opcode + uint64 length
inline constexpr std::size_t kFooterBody = 20;  // summary_start, summary_offset_start, crc

void put_u8(std::vector<std::uint8_t>& b, std::uint8_t v);
void put_u16(std::vector<std::uint8_t>& b, std::uint16_t v);
void put_u32(std::vector<std::uint8_t>& b, std::uint32_t v);
void put_u64(std::vector<std::uint8_t>& b, std::uint64_t v);
void put_string(std::vector<std::uint8_t>& b, const std::string& s);
void put_string_map(std::vector<std::uint8_t>& b, const std::map<std::string, std::string>& m);
void put_record(std::vector<std::uint8_t>& b, Opcode op, const std::vector<std::uint8_t>& body);

struct Cursor {
  const std::uint8_t* p;
  const std::uint8_t* end;
  bool ok = true;
  template <class T>
  T get() {
    if (end - p < static_cast<long>(sizeof(T))) {
      ok = false;
      return T{};
    }
    T v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i)
      v |= static_cast<T>(static_cast<T>(p[i]) << (8 * i));
    p += sizeof(T);
    return v;
  }
  std::string string();
  std::map<std::string, std::string> string_map();
  /// A uint32-byte-length-prefixed map of uint16 → uint64 (Chunk Index, Statistics).
  std::map<std::uint16_t, std::uint64_t> id_map();
  /// The next `n` bytes, or null (and !ok) when fewer remain.
  const std::uint8_t* bytes(std::uint64_t n);
};

std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc = 0);

/// zstd's frame into `out`; throws std::runtime_error naming zstd's error.
void zstd_compress(const std::vector<std::uint8_t>& in, int level, std::vector<std::uint8_t>& out);
/// false when `in` is no zstd frame of `size` bytes.
bool zstd_decompress(const std::uint8_t* in, std::size_t in_size, std::size_t size,
                     std::vector<std::uint8_t>& out);

/// A Chunk record's fields; `records` points into the bytes the cursor reads.
struct Chunk {
  std::uint64_t start_time = 0, end_time = 0, uncompressed_size = 0;
  std::uint32_t crc = 0;
  std::string compression;
  const std::uint8_t* records = nullptr;
  std::uint64_t records_size = 0;
};
Chunk parse_chunk(Cursor& c);
/// The chunk's records uncompressed into `out` (its CRC checked), or why not.
std::string unpack(const Chunk& k, std::vector<std::uint8_t>& out);

McapChunkIndex parse_chunk_index(Cursor& c);
McapStatistics parse_statistics(Cursor& c);

}  // namespace pkm::recording::detail
