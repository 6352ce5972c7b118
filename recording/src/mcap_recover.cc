// recover(): a file cut off (its writer killed) written again, whole and indexed.
#include <stdexcept>
#include <system_error>

#include "pkm/recording/mcap.h"

namespace pkm::recording {

McapRecovery recover(const std::filesystem::path& in, const std::filesystem::path& out,
                     McapOptions options) {
  const McapContents c = read_mcap(in);
  if (!c.leading_magic) throw std::runtime_error(in.string() + ": not an MCAP file");
  if (!c.error.empty()) throw std::runtime_error(in.string() + ": " + c.error);
  McapRecovery r;
  r.was_complete = c.complete && c.has_summary;
  r.dropped_bytes = std::filesystem::file_size(in) - c.valid_bytes;
  r.messages = c.messages.size();
  if (r.was_complete) {
    r.chunks = c.chunks;
    if (!std::filesystem::equivalent(in, out))
      std::filesystem::copy_file(in, out, std::filesystem::copy_options::overwrite_existing);
    return r;
  }
  // Written beside the output and renamed over it: a recovery that fails leaves `in` as it was.
  const auto partial = std::filesystem::path(out.string() + ".recovering");
  {
    McapWriter w(partial, c.profile, c.library, options);
    std::map<std::uint16_t, std::uint16_t> schema, channel;
    for (const auto& s : c.schemas) schema[s.id] = w.add_schema(s.name, s.encoding, s.data);
    for (const auto& ch : c.channels)
      channel[ch.id] = w.add_channel(ch.schema_id == 0 ? 0 : schema.at(ch.schema_id), ch.topic,
                                     ch.message_encoding, ch.metadata);
    for (const auto& m : c.messages)
      w.write_message(channel.at(m.channel_id), m.sequence, m.log_time_ns, m.publish_time_ns,
                      m.data.data(), m.data.size());
    w.finish();
    r.chunks = w.chunks();
  }
  std::filesystem::rename(partial, out);
  return r;
}

}  // namespace pkm::recording
