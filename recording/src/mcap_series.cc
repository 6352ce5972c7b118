#include "pkm/recording/mcap_series.h"

#include <algorithm>
#include <cstdio>

namespace pkm::recording {
namespace {

std::filesystem::path part_path(const std::filesystem::path& path, std::size_t index) {
  char suffix[16];
  std::snprintf(suffix, sizeof suffix, "_%04zu", index);
  return path.parent_path() / (path.stem().string() + suffix + path.extension().string());
}

}  // namespace

McapSeries::McapSeries(const std::filesystem::path& path, std::string profile, std::string library,
                       SplitPolicy policy, McapOptions options)
    : path_(path),
      profile_(std::move(profile)),
      library_(std::move(library)),
      policy_(policy),
      options_(options) {
  start_file();
}

McapSeries::~McapSeries() = default;  // the writer finishes its file

void McapSeries::start_file() {
  files_.push_back(policy_.splits() ? part_path(path_, files_.size()) : path_);
  file_.reset();  // finishes the previous file before the next one is created
  file_ = std::make_unique<McapWriter>(files_.back(), profile_, library_, options_);
  // The same ids in every file: add_schema/add_channel number from 1 and 0 in order.
  for (const auto& s : schemas_) file_->add_schema(s.name, s.encoding, s.data);
  for (const auto& c : channels_) file_->add_channel(c.schema_id, c.topic, c.encoding, c.metadata);
  for (const auto& [name, values] : metadata_) file_->add_metadata(name, values);
  file_messages_ = 0;
  std::uint16_t id = 0;
  for (const auto& c : channels_) {
    if (c.has_newest)  // not counted in file_messages_: the file's time starts with its own
      file_->write_message(id, c.sequence, c.log_time_ns, c.publish_time_ns, c.newest.data(),
                           c.newest.size());
    ++id;
  }
}

void McapSeries::add_metadata(const std::string& name,
                              const std::map<std::string, std::string>& values) {
  metadata_.emplace_back(name, values);
  file_->add_metadata(name, values);
}

void McapSeries::latch(std::uint16_t channel_id) {
  channels_.at(channel_id).latched = true;
}

std::uint16_t McapSeries::add_schema(const std::string& name, const std::string& encoding,
                                     const std::string& data) {
  schemas_.push_back({name, encoding, data});
  return file_->add_schema(name, encoding, data);
}

std::uint16_t McapSeries::add_channel(std::uint16_t schema_id, const std::string& topic,
                                      const std::string& message_encoding,
                                      const std::map<std::string, std::string>& metadata) {
  Channel c;
  c.schema_id = schema_id;
  c.topic = topic;
  c.encoding = message_encoding;
  c.metadata = metadata;
  channels_.push_back(std::move(c));
  return file_->add_channel(schema_id, topic, message_encoding, metadata);
}

bool McapSeries::file_is_full(std::uint64_t log_time_ns) const {
  if (file_messages_ == 0) return false;  // every file holds at least one message
  if (policy_.max_bytes > 0 && file_->bytes() >= policy_.max_bytes) return true;
  return policy_.max_seconds > 0 && log_time_ns >= first_log_time_ns_ &&
         static_cast<double>(log_time_ns - first_log_time_ns_) * 1e-9 >= policy_.max_seconds;
}

void McapSeries::write_message(std::uint16_t channel_id, std::uint32_t sequence,
                               std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                               const std::uint8_t* data, std::size_t size) {
  if (policy_.splits() && file_is_full(log_time_ns)) start_file();
  if (file_messages_ == 0) first_log_time_ns_ = log_time_ns;
  file_->write_message(channel_id, sequence, log_time_ns, publish_time_ns, data, size);
  if (auto& c = channels_.at(channel_id); c.latched && policy_.splits()) {
    c.has_newest = true;
    c.sequence = sequence;
    c.log_time_ns = log_time_ns;
    c.publish_time_ns = publish_time_ns;
    c.newest.assign(data, data + size);
  }
  ++file_messages_;
  ++messages_;
}

void McapSeries::flush() {
  file_->flush();
}

void McapSeries::finish() {
  file_->finish();
}

std::vector<std::filesystem::path> series_files(const std::filesystem::path& path) {
  const std::string stem = path.stem().string() + "_", ext = path.extension().string();
  auto is_part = [&](const std::string& name) {  // <stem>_NNNN<ext>
    if (name.size() != stem.size() + 4 + ext.size() || name.compare(0, stem.size(), stem) != 0 ||
        name.compare(name.size() - ext.size(), ext.size(), ext) != 0)
      return false;
    return std::all_of(name.begin() + stem.size(), name.begin() + stem.size() + 4,
                       [](char c) { return c >= '0' && c <= '9'; });
  };
  std::vector<std::filesystem::path> parts;
  std::error_code ignored;
  const auto dir = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
  for (const auto& entry : std::filesystem::directory_iterator(dir, ignored))
    if (is_part(entry.path().filename().string())) parts.push_back(entry.path());
  std::sort(parts.begin(), parts.end());
  if (parts.empty()) parts.push_back(path);
  return parts;
}

}  // namespace pkm::recording
