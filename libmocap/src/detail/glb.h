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

// A GLB file: the header, the JSON chunk padded with spaces, and the BIN chunk padded with zeros
// (left out when `bin` is empty), each chunk 4-byte aligned.
inline std::string AssembleGlb(const std::string& json, const void* bin, std::size_t bin_size) {
  const std::size_t json_len = (json.size() + 3) & ~std::size_t{3};
  const std::size_t bin_len = (bin_size + 3) & ~std::size_t{3};
  const std::size_t total = 12 + 8 + json_len + (bin_size == 0 ? 0 : 8 + bin_len);
  std::string out;
  out.reserve(total);
  AppendGlbU32(&out, kGlbMagic);
  AppendGlbU32(&out, 2);
  AppendGlbU32(&out, static_cast<std::uint32_t>(total));
  AppendGlbU32(&out, static_cast<std::uint32_t>(json_len));
  AppendGlbU32(&out, kGlbChunkJson);
  out += json;
  out.append(json_len - json.size(), ' ');
  if (bin_size > 0) {
    AppendGlbU32(&out, static_cast<std::uint32_t>(bin_len));
    AppendGlbU32(&out, kGlbChunkBin);
    out.append(static_cast<const char*>(bin), bin_size);
    out.append(bin_len - bin_size, '\0');
  }
  return out;
}

}  // namespace mocap::detail
