#include "pkm/scenarios/text_proto.h"

#include <fstream>
#include <sstream>

#include <google/protobuf/io/tokenizer.h>

namespace pkm::scenarios {
namespace {

class Collector final : public google::protobuf::io::ErrorCollector {
 public:
  explicit Collector(std::string file) : file_(std::move(file)) {}
  void AddError(int line, google::protobuf::io::ColumnNumber column,
                const std::string& message) override {
    if (first_.empty())  // the parser's lines and columns are 0-based
      first_ = file_ + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1) + ": " +
               message;
  }
  void AddWarning(int, google::protobuf::io::ColumnNumber, const std::string&) override {}
  const std::string& first() const { return first_; }

 private:
  std::string file_;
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
  Collector errors(path_.string());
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

}  // namespace pkm::scenarios
