#include "cyclone_cdr.h"

#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

namespace pkm_test::cyclone {

bool normalize(std::vector<char> bytes, const std::uint32_t* ops, std::uint32_t* consumed) {
  std::uint32_t off = 0;
  const auto size = static_cast<std::uint32_t>(bytes.size());
  if (dds_stream_normalize_data(bytes.data(), &off, size, false, kXcdr1, ops) == nullptr) {
    return false;
  }
  *consumed = off;
  return true;
}

void read(const std::vector<char>& bytes, void* sample, const std::uint32_t* ops) {
  dds_istream_t is;
  dds_istream_init(&is, static_cast<std::uint32_t>(bytes.size()), bytes.data(), kXcdr1);
  dds_stream_read(&is, static_cast<char*>(sample), ops);
  dds_istream_fini(&is);
}

std::vector<char> write(const void* sample, const std::uint32_t* ops) {
  dds_ostream_t os;
  dds_ostream_init(&os, 0, kXcdr1);
  dds_stream_write(&os, static_cast<const char*>(sample), ops);
  std::vector<char> out(os.m_buffer, os.m_buffer + os.m_index);
  dds_ostream_fini(&os);
  return out;
}

}  // namespace pkm_test::cyclone
