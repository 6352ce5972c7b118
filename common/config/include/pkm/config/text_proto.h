#pragma once
// The one configuration loader: protobuf text format with errors as "file:line:column: what".
// Syntax errors come from the protobuf parser; semantic errors (an unknown robot, a bad value)
// are reported at the field's own location through TextProtoFile::where().
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include <google/protobuf/message.h>
#include <google/protobuf/text_format.h>

namespace pkm::config {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A parsed file that remembers where each field was written.
class TextProtoFile {
 public:
  /// Parses `path` into `message`; throws ConfigError "file:line:column: …" (1-based) on any
  /// syntax error, unknown field or type mismatch, or "file: cannot read" when unreadable.
  TextProtoFile(const std::filesystem::path& path, google::protobuf::Message& message);
  /// Parses `text`, naming it `origin` in errors (e.g. "<command line>").
  TextProtoFile(std::string origin, const std::string& text, google::protobuf::Message& message);

  /// "file:line:column" of `field` (index for repeated fields) inside the sub-message reached by
  /// `path_to_message` — a list of (field name, index) pairs from the root. Falls back to the
  /// nearest enclosing location that exists, then to "file".
  std::string where(const std::vector<std::pair<std::string, int>>& path_to_message,
                    const std::string& field, int index = -1) const;
  /// Throws ConfigError "<where>: <what>".
  [[noreturn]] void fail(const std::vector<std::pair<std::string, int>>& path_to_message,
                         const std::string& field, int index, const std::string& what) const;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  const google::protobuf::Message* root_;
  google::protobuf::TextFormat::ParseInfoTree tree_;
};

}  // namespace pkm::config
