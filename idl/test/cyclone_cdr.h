// Thin wrapper over Cyclone's CDR stream functions (dds/ddsi/ddsi_cdrstream.h). Kept in its own
// translation unit: Cyclone's ddsi headers #define PID_* macros (q_protocol.h) that break Fast
// DDS's headers (ParameterTypes.hpp) when both are included in one file.
#pragma once

#include <cstdint>
#include <vector>

namespace pkm_test::cyclone {

// XCDR1 (plain CDR), the encoding of @final types on both vendors.
inline constexpr std::uint32_t kXcdr1 = 1;  // CDR_ENC_VERSION_1 in dds/ddsi/q_protocol.h

// Validates native-endian XCDR1 `bytes` (no encapsulation header) as a Cyclone reader does
// before it accepts a sample; `ops` is the descriptor's m_ops. Returns false if rejected,
// else sets *consumed to the length Cyclone parsed.
bool normalize(std::vector<char> bytes, const std::uint32_t* ops, std::uint32_t* consumed);

// Deserializes (already validated) bytes into the C sample `sample` (zeroed by the caller).
void read(const std::vector<char>& bytes, void* sample, const std::uint32_t* ops);

// Serializes the C sample as Cyclone's writer would (native endian, XCDR1, no header).
std::vector<char> write(const void* sample, const std::uint32_t* ops);

}  // namespace pkm_test::cyclone
