#include <algorithm>
#include <fstream>

#include "mcap_records.h"
#include "pkm/recording/mcap.h"

namespace pkm::recording {
using namespace detail;
namespace {

std::vector<std::uint8_t> file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

McapMessage parse_message(Cursor& c) {
  McapMessage m;
  m.channel_id = c.get<std::uint16_t>();
  m.sequence = c.get<std::uint32_t>();
  m.log_time_ns = c.get<std::uint64_t>();
  m.publish_time_ns = c.get<std::uint64_t>();
  if (c.ok) m.data.assign(c.p, c.end);
  c.p = c.end;
  return m;
}

// Reads the records of [p, end) into `c` (offsets counted from `begin`); false (c.error set) on
// a malformed one, true with c.truncated_tail when the bytes end inside a record.
bool read_records(const std::uint8_t* begin, const std::uint8_t* p, const std::uint8_t* end,
                  McapContents& c, bool in_chunk, bool& footer, bool& summary);

bool read_record(Opcode op, Cursor& cur, McapContents& c, bool& footer, bool& summary) {
  switch (op) {
    case Opcode::kHeader:
      c.profile = cur.string();
      c.library = cur.string();
      break;
    case Opcode::kSchema:
      if (!summary) {
        McapSchema s;
        s.id = cur.get<std::uint16_t>();
        s.name = cur.string();
        s.encoding = cur.string();
        s.data = cur.string();
        c.schemas.push_back(std::move(s));
      }
      break;
    case Opcode::kChannel:
      if (!summary) {
        McapChannel ch;
        ch.id = cur.get<std::uint16_t>();
        ch.schema_id = cur.get<std::uint16_t>();
        ch.topic = cur.string();
        ch.message_encoding = cur.string();
        ch.metadata = cur.string_map();
        c.channels.push_back(std::move(ch));
      }
      break;
    case Opcode::kMessage:
      c.messages.push_back(parse_message(cur));
      break;
    case Opcode::kMetadata: {
      McapMetadata m;
      m.name = cur.string();
      m.values = cur.string_map();
      c.metadata.push_back(std::move(m));
      break;
    }
    case Opcode::kChunk: {
      const Chunk k = parse_chunk(cur);
      if (!cur.ok) break;
      std::vector<std::uint8_t> records;
      if (c.error = unpack(k, records); !c.error.empty()) return false;
      ++c.chunks;
      if (std::find(c.compressions.begin(), c.compressions.end(), k.compression) ==
          c.compressions.end())
        c.compressions.push_back(k.compression);
      bool inner_footer = false;
      const auto* r = records.data();
      if (!read_records(r, r, r + records.size(), c, true, inner_footer, summary)) return false;
      if (c.truncated_tail) {
        c.error = "a chunk ends inside a record";
        return false;
      }
      break;
    }
    case Opcode::kDataEnd:
      summary = true;
      break;
    case Opcode::kStatistics:
      c.has_summary = true;
      c.statistics = parse_statistics(cur);
      break;
    case Opcode::kChunkIndex:
      c.chunk_indexes.push_back(parse_chunk_index(cur));
      break;
    case Opcode::kFooter:
      footer = true;
      break;
    default:
      break;  // Message Index, Summary Offset and records we do not use: skipped by length
  }
  return true;
}

bool read_records(const std::uint8_t* begin, const std::uint8_t* p, const std::uint8_t* end,
                  McapContents& c, bool in_chunk, bool& footer, bool& summary) {
  while (p < end) {
    if (footer) {  // after the Footer only the closing magic may follow
      c.complete = end - p == 8 && std::memcmp(p, kMagic, 8) == 0;
      if (!c.complete) c.error = "bytes after the Footer are not the closing magic";
      return c.complete;
    }
    if (static_cast<std::size_t>(end - p) < kRecordHead) break;
    Cursor head{p, end};
    const auto op = static_cast<Opcode>(head.get<std::uint8_t>());
    const auto len = head.get<std::uint64_t>();
    if (static_cast<std::uint64_t>(end - head.p) < len) break;
    Cursor cur{head.p, head.p + len};
    if (!read_record(op, cur, c, footer, summary)) return false;
    if (!cur.ok) {
      c.error = "malformed record at offset " + std::to_string(p - begin) +
                (in_chunk ? " of a chunk's records" : "");
      return false;
    }
    p = head.p + len;
    if (!in_chunk) c.valid_bytes = static_cast<std::uint64_t>(p - begin);
  }
  c.truncated_tail = p < end;
  return true;
}

}  // namespace

McapContents read_mcap(const std::filesystem::path& path) {
  McapContents c;
  const auto bytes = file_bytes(path);
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kMagic, 8) != 0) {
    c.error = "no MCAP magic";
    return c;
  }
  c.leading_magic = true;
  bool footer = false, summary = false;
  c.valid_bytes = 8;
  const auto* start = bytes.data();
  read_records(start, start + 8, start + bytes.size(), c, false, footer, summary);
  return c;
}

}  // namespace pkm::recording
