#pragma once
// CDR samples as JSON, driven by the IDL text alone: what `pkmctl echo` prints, and what any
// recording of ours decodes to without the generated headers. The IDL subset is the one
// idl/pkm_msgs.idl uses (modules, integer constants, typedefs of arrays, enums, structs of
// primitives, bounded strings, arrays, sequences and nested structs; annotations ignored), on the
// wire as XCDR1 (every struct is @final), either byte order.
#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace pkm::recording {

class IdlTypes {
 public:
  /// Parses `idl`; std::runtime_error "line L: what was expected" on anything outside the subset.
  explicit IdlTypes(const std::string& idl);
  ~IdlTypes();
  IdlTypes(IdlTypes&&) noexcept;
  IdlTypes& operator=(IdlTypes&&) noexcept;

  /// Whether `type` (fully scoped, "pkm::msg::JointState") is a struct of the IDL.
  bool has_struct(const std::string& type) const;
  std::vector<std::string> structs() const;

  /// One sample of struct `type` — CDR bytes with their 4-byte encapsulation header — as one
  /// JSON object, fields in IDL order (enums by name, NaN and infinities as "NaN", "Infinity",
  /// "-Infinity"). Empty (and `error` says why) when the bytes do not decode.
  std::string to_json(const std::string& type, const std::uint8_t* data, std::size_t size,
                      std::string* error = nullptr) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pkm::recording
