// The binary glTF container's little pieces, shared by the export (gltf.cpp) and the character
// patcher (character.cpp): its magic, chunk types and 32-bit little-endian words (not installed).
#pragma once

#include <cstdint>
#include <cstring>
#include <string>

namespace mocap::detail {

constexpr std::uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr std::uint32_t kGlbChunkJson = 0x4E4F534A;
constexpr std::uint32_t kGlbChunkBin = 0x004E4942;

// glTF is little-endian, as is every platform this builds on.
inline std::uint32_t GlbU32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  std::memcpy(&v, s.data() + at, 4);
  return v;
}

inline void AppendGlbU32(std::string* s, std::uint32_t v) {
  char b[4];
  std::memcpy(b, &v, 4);
  s->append(b, 4);
}

}  // namespace mocap::detail
