#include "pkm/recording/mcap.h"

#include <cstring>
#include <fstream>
#include <stdexcept>

namespace pkm::recording {
namespace {

constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};

void put_u16(std::vector<std::uint8_t>& b, std::uint16_t v) {
  for (int i = 0; i < 2; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put_u32(std::vector<std::uint8_t>& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put_u64(std::vector<std::uint8_t>& b, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put_string(std::vector<std::uint8_t>& b, const std::string& s) {  // uint32 length prefix
  put_u32(b, static_cast<std::uint32_t>(s.size()));
  b.insert(b.end(), s.begin(), s.end());
}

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
  std::string string() {
    const auto n = get<std::uint32_t>();
    if (!ok || end - p < static_cast<long>(n)) {
      ok = false;
      return {};
    }
    std::string s(reinterpret_cast<const char*>(p), n);
    p += n;
    return s;
  }
};

}  // namespace

McapWriter::McapWriter(const std::filesystem::path& path, const std::string& profile,
                       const std::string& library) {
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_)
    throw std::runtime_error("cannot create recording " + path.string() + ": " +
                             std::strerror(errno));
  std::fwrite(kMagic, 1, sizeof kMagic, file_);
  bytes_ = sizeof kMagic;
  std::vector<std::uint8_t> b;
  put_string(b, profile);
  put_string(b, library);
  record(Opcode::kHeader, b);
  flush();
}

McapWriter::~McapWriter() {
  if (!finished_) finish();
  if (file_) std::fclose(file_);
}

void McapWriter::record(Opcode op, const std::vector<std::uint8_t>& body) {
  std::uint8_t head[9];
  head[0] = static_cast<std::uint8_t>(op);
  const std::uint64_t n = body.size();
  for (int i = 0; i < 8; ++i) head[1 + i] = static_cast<std::uint8_t>(n >> (8 * i));
  std::fwrite(head, 1, sizeof head, file_);
  if (!body.empty()) std::fwrite(body.data(), 1, body.size(), file_);
  bytes_ += sizeof head + body.size();
}

std::uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding,
                                     const std::string& data) {
  const std::uint16_t id = next_schema_++;
  std::vector<std::uint8_t> b;
  put_u16(b, id);
  put_string(b, name);
  put_string(b, encoding);
  put_string(b, data);  // uint32 length + bytes
  record(Opcode::kSchema, b);
  return id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, const std::string& topic,
                                      const std::string& message_encoding,
                                      const std::map<std::string, std::string>& metadata) {
  const std::uint16_t id = next_channel_++;
  std::vector<std::uint8_t> b;
  put_u16(b, id);
  put_u16(b, schema_id);
  put_string(b, topic);
  put_string(b, message_encoding);
  std::vector<std::uint8_t> map;
  for (const auto& [k, v] : metadata) {
    put_string(map, k);
    put_string(map, v);
  }
  put_u32(b, static_cast<std::uint32_t>(map.size()));  // map: byte length, then entries
  b.insert(b.end(), map.begin(), map.end());
  record(Opcode::kChannel, b);
  return id;
}

void McapWriter::write_message(std::uint16_t channel_id, std::uint32_t sequence,
                               std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                               const std::uint8_t* data, std::size_t size) {
  body_.clear();
  put_u16(body_, channel_id);
  put_u32(body_, sequence);
  put_u64(body_, log_time_ns);
  put_u64(body_, publish_time_ns);
  body_.insert(body_.end(), data, data + size);  // the rest of the record
  record(Opcode::kMessage, body_);
  ++messages_;
}

void McapWriter::flush() {
  std::fflush(file_);
}

void McapWriter::finish() {
  std::vector<std::uint8_t> b;
  put_u32(b, 0);  // data section CRC not computed
  record(Opcode::kDataEnd, b);
  b.clear();
  put_u64(b, 0);  // no summary section
  put_u64(b, 0);
  put_u32(b, 0);
  record(Opcode::kFooter, b);
  std::fwrite(kMagic, 1, sizeof kMagic, file_);
  bytes_ += sizeof kMagic;
  flush();
  finished_ = true;
}

McapContents read_mcap(const std::filesystem::path& path) {
  McapContents c;
  std::ifstream in(path, std::ios::binary);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kMagic, 8) != 0) {
    c.error = "no MCAP magic";
    return c;
  }
  c.leading_magic = true;
  std::size_t pos = 8;
  bool footer = false;
  while (pos < bytes.size()) {
    if (footer) {  // after the Footer only the closing magic may follow
      c.complete = bytes.size() - pos == 8 && std::memcmp(bytes.data() + pos, kMagic, 8) == 0;
      if (!c.complete) c.error = "bytes after the Footer are not the closing magic";
      return c;
    }
    if (bytes.size() - pos < 9) {
      c.truncated_tail = true;
      return c;
    }
    const auto op = static_cast<Opcode>(bytes[pos]);
    std::uint64_t len = 0;
    for (int i = 0; i < 8; ++i) len |= static_cast<std::uint64_t>(bytes[pos + 1 + i]) << (8 * i);
    if (bytes.size() - pos - 9 < len) {
      c.truncated_tail = true;
      return c;
    }
    Cursor cur{bytes.data() + pos + 9, bytes.data() + pos + 9 + len};
    switch (op) {
      case Opcode::kHeader:
        c.profile = cur.string();
        c.library = cur.string();
        break;
      case Opcode::kSchema: {
        McapSchema s;
        s.id = cur.get<std::uint16_t>();
        s.name = cur.string();
        s.encoding = cur.string();
        s.data = cur.string();
        c.schemas.push_back(s);
        break;
      }
      case Opcode::kChannel: {
        McapChannel ch;
        ch.id = cur.get<std::uint16_t>();
        ch.schema_id = cur.get<std::uint16_t>();
        ch.topic = cur.string();
        ch.message_encoding = cur.string();
        c.channels.push_back(ch);
        break;
      }
      case Opcode::kMessage: {
        McapMessage m;
        m.channel_id = cur.get<std::uint16_t>();
        m.sequence = cur.get<std::uint32_t>();
        m.log_time_ns = cur.get<std::uint64_t>();
        m.publish_time_ns = cur.get<std::uint64_t>();
        if (cur.ok) m.data.assign(cur.p, cur.end);
        c.messages.push_back(std::move(m));
        break;
      }
      case Opcode::kFooter:
        footer = true;
        break;
      default:
        break;  // DataEnd and records we do not use are skipped by length
    }
    if (!cur.ok) {
      c.error = "malformed record at offset " + std::to_string(pos);
      return c;
    }
    pos += 9 + len;
  }
  return c;
}

}  // namespace pkm::recording
