#include "api/glb.hpp"

#include <cstdint>

#include "api/json_read.hpp"

namespace swatchd::api::upload {
namespace {

constexpr std::uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr std::uint32_t kChunkJson = 0x4E4F534A;
constexpr std::uint32_t kChunkBin = 0x004E4942;

std::uint32_t le32(const std::string& s, std::size_t offset) {
  const auto b = [&](std::size_t i) {
    return static_cast<std::uint32_t>(static_cast<unsigned char>(s[offset + i]));
  };
  return b(0) | (b(1) << 8) | (b(2) << 16) | (b(3) << 24);
}

std::string hex32(std::uint32_t v) {
  static const char* digits = "0123456789ABCDEF";
  std::string out = "0x";
  for (int shift = 28; shift >= 0; shift -= 4) out += digits[(v >> shift) & 0xf];
  return out;
}

Err check_header(const std::string& glb) {
  const std::size_t size = glb.size();
  if (size < 12) {
    return malformed("GLB header truncated: 12 bytes required, " + std::to_string(size) +
                     " present");
  }
  if (le32(glb, 0) != kGlbMagic) return malformed("GLB magic must be \"glTF\"");
  if (const auto version = le32(glb, 4); version != 2) {
    return malformed("GLB version = " + std::to_string(version) + "; only version 2 is supported");
  }
  if (const std::uint64_t length = le32(glb, 8); length != size) {
    return malformed("GLB length field = " + std::to_string(length) + " but the upload is " +
                     std::to_string(size) + " bytes; they must be equal");
  }
  return std::nullopt;
}

struct Chunk {
  std::uint32_t type = 0;
  std::string_view bytes;
};

// The chunk at `offset` (>= 12, < size), its length checked against what follows.
Err read_chunk(const std::string& glb, std::size_t offset, const std::string& which, Chunk& out) {
  const std::size_t size = glb.size();
  if (size - offset < 8) {
    return malformed(which + ": chunk header truncated, 8 bytes required, " +
                     std::to_string(size - offset) + " present");
  }
  const std::uint64_t length = le32(glb, offset);
  const std::size_t data = offset + 8;
  // size - data cannot underflow: size - offset >= 8 was checked above.
  if (length > size - data) {
    return malformed(which + ": chunk length = " + std::to_string(length) +
                     " runs past the end of the file (" + std::to_string(size - data) +
                     " bytes follow its 8-byte header)");
  }
  if (length % 4 != 0) {
    return malformed(which + ": chunk length = " + std::to_string(length) +
                     " is not a multiple of 4 (chunks must be 4-byte aligned)");
  }
  out.type = le32(glb, offset + 4);
  out.bytes = std::string_view(glb.data() + data, static_cast<std::size_t>(length));
  return std::nullopt;
}

// Where a chunk may stand: JSON first and only there, BIN at most once and right after it.
Err place_chunk(const Chunk& c, std::size_t index, const std::string& which, GlbParts& parts) {
  if (index == 0) {
    if (c.type != kChunkJson) {
      return malformed(which + ": the first chunk must be JSON (type 0x4E4F534A), found " +
                       hex32(c.type));
    }
    if (c.bytes.empty()) return malformed(which + ": the JSON chunk is empty");
    parts.json = c.bytes;
  } else if (c.type == kChunkJson) {
    return malformed(which + ": a GLB has exactly one JSON chunk");
  } else if (c.type == kChunkBin) {
    if (parts.has_bin) return malformed(which + ": a GLB has at most one BIN chunk");
    if (index != 1) return malformed(which + ": the BIN chunk must directly follow the JSON chunk");
    parts.has_bin = true;
    parts.bin = c.bytes;
  }
  // Chunks of unknown type after the JSON chunk are skipped, as the spec requires.
  return std::nullopt;
}

}  // namespace

Expected<GlbParts> parse_glb(const std::string& glb) {
  SWATCHD_TRY(check_header(glb));
  GlbParts parts;
  std::size_t chunk = 0;
  for (std::size_t offset = 12; offset < glb.size(); ++chunk) {
    const std::string which =
        "GLB chunk " + std::to_string(chunk) + " (at byte " + std::to_string(offset) + ")";
    Chunk c;
    SWATCHD_TRY(read_chunk(glb, offset, which, c));
    SWATCHD_TRY(place_chunk(c, chunk, which, parts));
    offset += 8 + c.bytes.size();
  }
  if (chunk == 0) return malformed("GLB has no chunks: a JSON chunk is required");
  // The JSON chunk is padded with spaces (0x20); tolerate the NULs some exporters write.
  while (!parts.json.empty() && parts.json.back() == '\0') parts.json.remove_suffix(1);
  if (parts.json.empty()) return malformed("GLB JSON chunk holds only padding");
  return parts;
}

}  // namespace swatchd::api::upload
