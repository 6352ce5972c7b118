#include "pkm/recording/cdr_json.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace pkm::recording {
namespace {

struct Token {
  std::string text;
  int line;
};

std::vector<Token> tokenize(const std::string& s) {
  std::vector<Token> out;
  int line = 1;
  for (std::size_t i = 0; i < s.size();) {
    const char c = s[i];
    if (c == '\n') ++line;
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
    } else if (s.compare(i, 2, "//") == 0) {
      while (i < s.size() && s[i] != '\n') ++i;
    } else if (s.compare(i, 2, "/*") == 0) {
      const auto end = s.find("*/", i + 2);
      for (std::size_t k = i; k < std::min(end, s.size()); ++k) line += s[k] == '\n';
      i = end == std::string::npos ? s.size() : end + 2;
    } else if (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '@') {
      std::size_t j = i + 1;
      while (j < s.size() && (std::isalnum(static_cast<unsigned char>(s[j])) || s[j] == '_' ||
                              (s[j] == ':' && j + 1 < s.size() && s[j + 1] == ':') ||
                              (s[j] == ':' && j > 0 && s[j - 1] == ':')))
        ++j;
      out.push_back({s.substr(i, j - i), line});
      i = j;
    } else if (c == '"') {
      const auto end = s.find('"', i + 1);
      out.push_back({s.substr(i, end - i + 1), line});
      i = end == std::string::npos ? s.size() : end + 1;
    } else {
      out.push_back({std::string(1, c), line});
      ++i;
    }
  }
  return out;
}

enum class Kind { kPrimitive, kString, kEnum, kStruct, kArray, kSequence };

struct Type;
using TypeRef = std::shared_ptr<const Type>;

struct Member {
  std::string name;
  TypeRef type;
};

struct Type {
  Kind kind = Kind::kPrimitive;
  std::string name;  // primitive keyword, or the scoped name
  int size = 0;      // primitives: bytes
  bool is_signed = false, is_float = false, is_bool = false, is_char = false;
  std::vector<std::string> enumerators;
  std::vector<Member> members;
  TypeRef element;       // array / sequence
  long long length = 0;  // array: elements
};

TypeRef primitive(const std::string& name, int size, bool is_signed, bool is_float = false) {
  auto t = std::make_shared<Type>();
  t->name = name;
  t->size = size;
  t->is_signed = is_signed;
  t->is_float = is_float;
  t->is_bool = name == "boolean";
  t->is_char = name == "char";
  return t;
}

}  // namespace

struct IdlTypes::Impl {
  std::map<std::string, TypeRef> types;  // scoped names: structs, enums, typedefs
  std::map<std::string, long long> constants;
  std::vector<std::string> struct_names;

  // --- parsing ---------------------------------------------------------------------------------
  std::vector<Token> tokens;
  std::size_t at = 0;
  std::vector<std::string> scope;

  [[noreturn]] void fail(const std::string& what) const {
    const int line =
        at < tokens.size() ? tokens[at].line : (tokens.empty() ? 0 : tokens.back().line);
    throw std::runtime_error("line " + std::to_string(line) + ": " + what);
  }
  const std::string& peek(std::size_t ahead = 0) const {
    static const std::string end;
    return at + ahead < tokens.size() ? tokens[at + ahead].text : end;
  }
  std::string next() {
    if (at >= tokens.size()) fail("unexpected end of the IDL");
    return tokens[at++].text;
  }
  void expect(const std::string& t) {
    if (peek() != t) fail("expected '" + t + "', got '" + peek() + "'");
    ++at;
  }
  void skip_annotations() {
    while (!peek().empty() && peek()[0] == '@') {
      ++at;
      if (peek() == "(") {
        while (next() != ")") {
        }
      }
    }
  }
  std::string scoped(const std::string& name) const {
    std::string s;
    for (const auto& m : scope) s += m + "::";
    return s + name;
  }
  // A name as written, looked up from the innermost scope out.
  std::string resolve_name(const std::string& name) const {
    if (name.rfind("::", 0) == 0) return name.substr(2);
    for (int depth = static_cast<int>(scope.size()); depth >= 0; --depth) {
      std::string s;
      for (int i = 0; i < depth; ++i) s += scope[i] + "::";
      if (types.count(s + name) || constants.count(s + name)) return s + name;
    }
    return name;
  }
  long long value() {
    const std::string t = next();
    if (std::isdigit(static_cast<unsigned char>(t[0]))) return std::stoll(t, nullptr, 0);
    const auto it = constants.find(resolve_name(t));
    if (it == constants.end()) fail("unknown constant '" + t + "'");
    return it->second;
  }
  TypeRef type_spec() {
    std::string t = next();
    if (t == "unsigned") {
      const std::string a = next();
      if (a == "long" && peek() == "long") {
        ++at;
        return primitive("unsigned long long", 8, false);
      }
      if (a == "long") return primitive("unsigned long", 4, false);
      if (a == "short") return primitive("unsigned short", 2, false);
      fail("expected long or short after unsigned");
    }
    if (t == "long" && peek() == "long") {
      ++at;
      return primitive("long long", 8, true);
    }
    if (t == "long") return primitive("long", 4, true);
    if (t == "short") return primitive("short", 2, true);
    if (t == "double") return primitive("double", 8, true, true);
    if (t == "float") return primitive("float", 4, true, true);
    if (t == "boolean") return primitive("boolean", 1, false);
    if (t == "octet" || t == "uint8") return primitive("octet", 1, false);
    if (t == "int8") return primitive("int8", 1, true);
    if (t == "char") return primitive("char", 1, true);
    if (t == "int16") return primitive("short", 2, true);
    if (t == "uint16") return primitive("unsigned short", 2, false);
    if (t == "int32") return primitive("long", 4, true);
    if (t == "uint32") return primitive("unsigned long", 4, false);
    if (t == "int64") return primitive("long long", 8, true);
    if (t == "uint64") return primitive("unsigned long long", 8, false);
    if (t == "string") {
      if (peek() == "<") {
        ++at;
        (void)value();
        expect(">");
      }
      auto s = std::make_shared<Type>();
      s->kind = Kind::kString;
      s->name = "string";
      return s;
    }
    if (t == "sequence") {
      expect("<");
      auto s = std::make_shared<Type>();
      s->kind = Kind::kSequence;
      s->element = type_spec();
      if (peek() == ",") {
        ++at;
        (void)value();
      }
      expect(">");
      return s;
    }
    const auto it = types.find(resolve_name(t));
    if (it == types.end()) fail("unknown type '" + t + "'");
    return it->second;
  }
  // `base NAME[D1][D2]…` as the array type of base.
  TypeRef with_dimensions(TypeRef base) {
    std::vector<long long> dims;
    while (peek() == "[") {
      ++at;
      dims.push_back(value());
      expect("]");
    }
    for (auto d = dims.rbegin(); d != dims.rend(); ++d) {
      auto a = std::make_shared<Type>();
      a->kind = Kind::kArray;
      a->element = base;
      a->length = *d;
      base = a;
    }
    return base;
  }
  void definition() {
    skip_annotations();
    const std::string t = next();
    if (t == "module") {
      scope.push_back(next());
      expect("{");
      while (peek() != "}") definition();
      expect("}");
      expect(";");
      scope.pop_back();
    } else if (t == "const") {
      (void)type_spec();
      const std::string name = next();
      expect("=");
      constants[scoped(name)] = value();
      expect(";");
    } else if (t == "typedef") {
      TypeRef base = type_spec();
      const std::string name = next();
      types[scoped(name)] = with_dimensions(base);
      expect(";");
    } else if (t == "enum") {
      auto e = std::make_shared<Type>();
      e->kind = Kind::kEnum;
      e->name = scoped(next());
      expect("{");
      while (peek() != "}") {
        skip_annotations();
        e->enumerators.push_back(next());
        if (peek() == ",") ++at;
      }
      expect("}");
      expect(";");
      types[e->name] = e;
    } else if (t == "struct") {
      auto s = std::make_shared<Type>();
      s->kind = Kind::kStruct;
      s->name = scoped(next());
      expect("{");
      while (peek() != "}") {
        skip_annotations();
        TypeRef member_type = type_spec();
        const std::string name = next();
        s->members.push_back({name, with_dimensions(member_type)});
        expect(";");
      }
      expect("}");
      expect(";");
      types[s->name] = s;
      struct_names.push_back(s->name);
    } else {
      --at;
      fail("expected module, const, typedef, enum or struct, got '" + t + "'");
    }
  }

  // --- decoding --------------------------------------------------------------------------------
  struct Reader {
    const std::uint8_t* data;
    std::size_t size, pos;  // pos counts from the start of the body (after the header)
    bool little;
    bool align(std::size_t n) {
      pos = (pos + n - 1) / n * n;
      return pos <= size;
    }
    bool bytes(void* out, std::size_t n) {
      if (pos + n > size) return false;
      std::memcpy(out, data + pos, n);
      if (!little)
        std::reverse(static_cast<std::uint8_t*>(out), static_cast<std::uint8_t*>(out) + n);
      pos += n;
      return true;
    }
  };

  static void number(std::string& out, double v) {
    if (std::isnan(v)) {
      out += "\"NaN\"";
    } else if (std::isinf(v)) {
      out += v > 0 ? "\"Infinity\"" : "\"-Infinity\"";
    } else {
      char b[32];
      std::snprintf(b, sizeof b, "%.17g", v);
      out += b;
    }
  }
  static void quoted(std::string& out, const std::string& s) {
    out += '"';
    for (char c : s) {
      if (c == '"' || c == '\\') {
        out += '\\';
        out += c;
      } else if (static_cast<unsigned char>(c) < 0x20) {
        char b[8];
        std::snprintf(b, sizeof b, "\\u%04x", c);
        out += b;
      } else {
        out += c;
      }
    }
    out += '"';
  }

  bool decode(const Type& t, Reader& r, std::string& out) const {
    switch (t.kind) {
      case Kind::kPrimitive: {
        if (!r.align(std::min(t.size, 8))) return false;
        std::uint64_t raw = 0;
        if (!r.bytes(&raw, static_cast<std::size_t>(t.size))) return false;
        if (t.is_float) {
          if (t.size == 8) {
            double d;
            std::memcpy(&d, &raw, 8);
            number(out, d);
          } else {
            float f;
            std::memcpy(&f, &raw, 4);
            number(out, f);
          }
        } else if (t.is_bool) {
          out += raw ? "true" : "false";
        } else if (t.is_signed) {
          const int shift = 64 - 8 * t.size;
          out += std::to_string(static_cast<long long>(raw << shift) >> shift);
        } else {
          out += std::to_string(static_cast<unsigned long long>(raw));
        }
        return true;
      }
      case Kind::kEnum: {
        std::uint32_t v = 0;
        if (!r.align(4) || !r.bytes(&v, 4)) return false;
        if (v < t.enumerators.size())
          quoted(out, t.enumerators[v]);
        else
          out += std::to_string(v);
        return true;
      }
      case Kind::kString: {
        std::uint32_t n = 0;
        if (!r.align(4) || !r.bytes(&n, 4) || r.pos + n > r.size) return false;
        std::string s(reinterpret_cast<const char*>(r.data + r.pos), n);
        r.pos += n;
        if (!s.empty() && s.back() == '\0') s.pop_back();
        quoted(out, s);
        return true;
      }
      case Kind::kArray:
      case Kind::kSequence: {
        std::uint32_t n = static_cast<std::uint32_t>(t.length);
        if (t.kind == Kind::kSequence && (!r.align(4) || !r.bytes(&n, 4))) return false;
        if (n > r.size) return false;  // a corrupt length
        out += '[';
        for (std::uint32_t i = 0; i < n; ++i) {
          if (i) out += ", ";
          if (!decode(*t.element, r, out)) return false;
        }
        out += ']';
        return true;
      }
      case Kind::kStruct: {
        out += '{';
        for (std::size_t i = 0; i < t.members.size(); ++i) {
          if (i) out += ", ";
          quoted(out, t.members[i].name);
          out += ": ";
          if (!decode(*t.members[i].type, r, out)) return false;
        }
        out += '}';
        return true;
      }
    }
    return false;
  }
};

IdlTypes::IdlTypes(const std::string& idl) : impl_(std::make_unique<Impl>()) {
  impl_->tokens = tokenize(idl);
  while (impl_->at < impl_->tokens.size()) impl_->definition();
  impl_->tokens.clear();
}
IdlTypes::~IdlTypes() = default;
IdlTypes::IdlTypes(IdlTypes&&) noexcept = default;
IdlTypes& IdlTypes::operator=(IdlTypes&&) noexcept = default;

bool IdlTypes::has_struct(const std::string& type) const {
  const auto it = impl_->types.find(type);
  return it != impl_->types.end() && it->second->kind == Kind::kStruct;
}
std::vector<std::string> IdlTypes::structs() const {
  return impl_->struct_names;
}

std::string IdlTypes::to_json(const std::string& type, const std::uint8_t* data, std::size_t size,
                              std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return std::string();
  };
  if (!has_struct(type)) return fail("no struct " + type + " in the IDL");
  if (size < 4) return fail("shorter than the encapsulation header");
  // XCDR1 plain CDR: {0x00, 0x00} big endian, {0x00, 0x01} little endian.
  if (data[0] != 0 || data[1] > 1)
    return fail("not plain CDR (encapsulation " + std::to_string(data[0]) + "," +
                std::to_string(data[1]) + ")");
  Impl::Reader r{data + 4, size - 4, 0, data[1] == 1};
  std::string out;
  if (!impl_->decode(*impl_->types.at(type), r, out)) return fail("the sample ends early");
  return out;
}

}  // namespace pkm::recording
