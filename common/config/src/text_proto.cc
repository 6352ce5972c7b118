#include "pkm/config/text_proto.h"

#include <algorithm>
#include <fstream>
#include <sstream>

#include <google/protobuf/io/tokenizer.h>

namespace pkm::config {
namespace {

class Collector final : public google::protobuf::io::ErrorCollector {
 public:
  Collector(std::string file, const std::string& text) : file_(std::move(file)), text_(text) {}
  void AddError(int line, google::protobuf::io::ColumnNumber column,
                const std::string& message) override {
    if (!first_.empty()) return;
    locate_value(message, line, column);
    // The parser's lines and columns are 0-based.
    first_ =
        file_ + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1) + ": " + message;
  }
  void AddWarning(int, google::protobuf::io::ColumnNumber, const std::string&) override {}
  const std::string& first() const { return first_; }

 private:
  // The parser reports a bad value (`mode: SOMETIMES`) at the token after it, often the next
  // line: point at the value itself, its last occurrence before the reported position.
  void locate_value(const std::string& message, int& line, int& column) const {
    const auto open = message.find("value of \"");
    if (open == std::string::npos) return;
    const auto start = open + 10, close = message.find('"', start);
    if (close == std::string::npos) return;
    const std::string value = message.substr(start, close - start);
    std::size_t offset = 0;
    for (int l = 0; l < line && offset != std::string::npos; ++l)
      offset = text_.find('\n', offset) == std::string::npos ? std::string::npos
                                                             : text_.find('\n', offset) + 1;
    if (offset == std::string::npos) return;
    const auto at = text_.rfind(value, offset + column);
    if (at == std::string::npos) return;
    line = static_cast<int>(std::count(text_.begin(), text_.begin() + at, '\n'));
    column = static_cast<int>(
        at - (text_.rfind('\n', at) == std::string::npos ? 0 : text_.rfind('\n', at) + 1));
  }
  std::string file_;
  const std::string& text_;
  std::string first_;
};

}  // namespace

namespace {
std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path.string() + ": cannot read the file");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}
}  // namespace

TextProtoFile::TextProtoFile(const std::filesystem::path& path, google::protobuf::Message& message)
    : TextProtoFile(path.string(), read_file(path), message) {}

TextProtoFile::TextProtoFile(std::string origin, const std::string& text,
                             google::protobuf::Message& message)
    : path_(std::move(origin)), root_(&message) {
  Collector errors(path_.string(), text);
  google::protobuf::TextFormat::Parser parser;
  parser.RecordErrorsTo(&errors);
  parser.WriteLocationsTo(&tree_);
  if (!parser.ParseFromString(text, &message))
    throw ConfigError(errors.first().empty() ? path_.string() + ": cannot parse" : errors.first());
}

std::string TextProtoFile::where(const std::vector<std::pair<std::string, int>>& path_to_message,
                                 const std::string& field, int index) const {
  using google::protobuf::FieldDescriptor;
  const google::protobuf::TextFormat::ParseInfoTree* tree = &tree_;
  const google::protobuf::Descriptor* descriptor = root_->GetDescriptor();
  std::string fallback = path_.string();
  for (const auto& [name, i] : path_to_message) {
    const FieldDescriptor* f = descriptor->FindFieldByName(name);
    if (!f || f->message_type() == nullptr) return fallback;
    const auto loc = tree->GetLocation(f, f->is_repeated() ? i : -1);
    if (loc.line >= 0)
      fallback = path_.string() + ":" + std::to_string(loc.line + 1) + ":" +
                 std::to_string(loc.column + 1);
    tree = tree->GetTreeForNested(f, f->is_repeated() ? i : -1);
    if (!tree) return fallback;
    descriptor = f->message_type();
  }
  const FieldDescriptor* f = descriptor->FindFieldByName(field);
  if (!f) return fallback;
  const auto loc = tree->GetLocation(f, f->is_repeated() ? std::max(index, 0) : -1);
  if (loc.line < 0) return fallback;
  return path_.string() + ":" + std::to_string(loc.line + 1) + ":" + std::to_string(loc.column + 1);
}

void TextProtoFile::fail(const std::vector<std::pair<std::string, int>>& path_to_message,
                         const std::string& field, int index, const std::string& what) const {
  throw ConfigError(where(path_to_message, field, index) + ": " + what);
}

}  // namespace pkm::config
