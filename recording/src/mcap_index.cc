// check_index: a file read the way an indexed reader reads it (Footer → summary → Chunk Index →
// chunk → Message Index → message), each step checked against what it points at.
#include <fstream>

#include "mcap_records.h"
#include "pkm/recording/mcap.h"

namespace pkm::recording {
using namespace detail;
namespace {

struct Record {
  Opcode op;
  Cursor body;
  std::uint64_t end;  // file offset after it
};

// The record at `offset` of `bytes`, or a cursor that is !ok.
Record record_at(const std::vector<std::uint8_t>& bytes, std::uint64_t offset) {
  Record r{Opcode::kHeader, Cursor{nullptr, nullptr, false}, 0};
  if (offset > bytes.size() || bytes.size() - offset < kRecordHead) return r;
  Cursor head{bytes.data() + offset, bytes.data() + bytes.size()};
  r.op = static_cast<Opcode>(head.get<std::uint8_t>());
  const auto len = head.get<std::uint64_t>();
  if (static_cast<std::uint64_t>(head.end - head.p) < len) return r;
  r.body = Cursor{head.p, head.p + len};
  r.end = offset + kRecordHead + len;
  return r;
}

struct Checker {
  const std::vector<std::uint8_t>& bytes;
  McapIndexCheck result;
  std::map<std::uint16_t, std::uint64_t> per_channel;
  std::uint64_t last_time = 0;

  bool fail(std::string why) {
    result.ok = false;
    result.error = std::move(why);
    return false;
  }
  bool message_index(const McapChunkIndex& i, std::uint16_t channel, std::uint64_t offset,
                     std::uint64_t chunk_end, const std::vector<std::uint8_t>& records);
  bool chunk(const McapChunkIndex& i);
  bool summary(std::uint64_t start, std::uint64_t offsets_start, std::uint64_t footer,
               McapStatistics& stats, std::vector<McapChunkIndex>& chunks);
};

bool Checker::message_index(const McapChunkIndex& i, std::uint16_t channel, std::uint64_t offset,
                            std::uint64_t chunk_end, const std::vector<std::uint8_t>& records) {
  auto r = record_at(bytes, offset);
  if (!r.body.ok || r.op != Opcode::kMessageIndex || offset < chunk_end ||
      r.end > chunk_end + i.message_index_length)
    return fail("the Message Index of channel " + std::to_string(channel) + " at offset " +
                std::to_string(offset) + " is not one after its chunk");
  if (r.body.get<std::uint16_t>() != channel) return fail("a Message Index names another channel");
  const auto n = r.body.get<std::uint32_t>();
  if (!r.body.ok || n % 16 != 0) return fail("a Message Index's entries are malformed");
  for (std::uint32_t k = 0; k < n / 16; ++k) {
    const auto time = r.body.get<std::uint64_t>(), at = r.body.get<std::uint64_t>();
    Record m = record_at(records, at);
    if (!m.body.ok || m.op != Opcode::kMessage || m.body.get<std::uint16_t>() != channel)
      return fail("a Message Index entry does not point at a message of its channel");
    m.body.get<std::uint32_t>();
    if (m.body.get<std::uint64_t>() != time || time < i.message_start_time ||
        time > i.message_end_time)
      return fail("a Message Index entry's time is not its message's, or outside its chunk's");
    result.log_times_in_order = result.log_times_in_order && time >= last_time;
    last_time = time;
    ++per_channel[channel];
    ++result.messages;
  }
  return true;
}

bool Checker::chunk(const McapChunkIndex& i) {
  auto r = record_at(bytes, i.chunk_start_offset);
  if (!r.body.ok || r.op != Opcode::kChunk || r.end - i.chunk_start_offset != i.chunk_length)
    return fail("a Chunk Index points at offset " + std::to_string(i.chunk_start_offset) +
                ", where no chunk of its length is");
  Cursor c = r.body;
  const Chunk k = parse_chunk(c);
  if (!c.ok || k.start_time != i.message_start_time || k.end_time != i.message_end_time ||
      k.uncompressed_size != i.uncompressed_size || k.records_size != i.compressed_size ||
      k.compression != i.compression)
    return fail("a chunk does not agree with its Chunk Index");
  std::vector<std::uint8_t> records;
  if (const auto why = unpack(k, records); !why.empty()) return fail(why);
  // Messages in index order: by time across channels would need a merge; per chunk the
  // recorder's log times rise, so channel by channel each index must rise too.
  const std::uint64_t before = last_time;
  for (const auto& [channel, offset] : i.message_index_offsets) {
    last_time = before;
    if (!message_index(i, channel, offset, r.end, records)) return false;
  }
  last_time = k.end_time;
  ++result.chunks;
  return true;
}

bool Checker::summary(std::uint64_t start, std::uint64_t offsets_start, std::uint64_t footer,
                      McapStatistics& stats, std::vector<McapChunkIndex>& chunks) {
  bool have_stats = false;
  for (std::uint64_t at = start; at < offsets_start;) {
    auto r = record_at(bytes, at);
    if (!r.body.ok || r.end > offsets_start) return fail("the summary section is malformed");
    if (r.op == Opcode::kStatistics) stats = parse_statistics(r.body), have_stats = true;
    if (r.op == Opcode::kChunkIndex) chunks.push_back(parse_chunk_index(r.body));
    if (!r.body.ok) return fail("a summary record is malformed");
    at = r.end;
  }
  for (std::uint64_t at = offsets_start; at < footer;) {
    auto r = record_at(bytes, at);
    if (!r.body.ok || r.op != Opcode::kSummaryOffset || r.end > footer)
      return fail("a Summary Offset is malformed");
    const auto op = static_cast<Opcode>(r.body.get<std::uint8_t>());
    const auto group = r.body.get<std::uint64_t>();
    if (record_at(bytes, group).op != op || group < start || group >= offsets_start)
      return fail("a Summary Offset points at no record of its group");
    at = r.end;
  }
  return have_stats || fail("the summary has no Statistics record");
}

}  // namespace

McapIndexCheck check_index(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in),
                                        std::istreambuf_iterator<char>()};
  Checker k{bytes, {}, {}, 0};
  const std::size_t tail = kRecordHead + kFooterBody + 8;
  if (bytes.size() < 8 + tail || std::memcmp(bytes.data() + bytes.size() - 8, kMagic, 8) != 0) {
    k.fail("no closing magic: the file is not finished (pkmctl recover writes its summary)");
    return k.result;
  }
  const std::uint64_t footer = bytes.size() - tail;
  auto f = record_at(bytes, footer);
  const auto start = f.body.get<std::uint64_t>(), offsets = f.body.get<std::uint64_t>();
  const auto crc = f.body.get<std::uint32_t>();
  if (f.op != Opcode::kFooter || !f.body.ok) return k.fail("no Footer before the magic"), k.result;
  if (start == 0 || offsets < start || offsets > footer)
    return k.fail("the file is not indexed (no summary section)"), k.result;
  if (crc != 0 && crc32(bytes.data() + start, footer + kRecordHead + 16 - start) != crc)
    return k.fail("the summary's CRC does not match"), k.result;
  McapStatistics stats;
  std::vector<McapChunkIndex> chunks;
  if (!k.summary(start, offsets, footer, stats, chunks)) return k.result;
  k.result.ok = true;
  for (const auto& i : chunks)
    if (!k.chunk(i)) return k.result;
  if (stats.message_count != k.result.messages || stats.chunk_count != chunks.size() ||
      stats.channel_message_counts != k.per_channel)
    k.fail("the Statistics do not count what the indexes hold: " +
           std::to_string(stats.message_count) + " messages, " + std::to_string(k.result.messages) +
           " indexed");
  return k.result;
}

}  // namespace pkm::recording
