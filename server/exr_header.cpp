#include "server/exr_header.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <map>

namespace swatchd::server {
namespace {

// The value layout OpenEXR 3.1 reads for each type it knows. A fixed-size type is read by its
// layout whatever size the attribute declares, so the declared size must be that layout's.
const std::map<std::string, std::size_t>& fixed_sizes() {
  // clang-format off
  static const std::map<std::string, std::size_t> sizes = {
      {"box2i", 16}, {"box2f", 16}, {"chromaticities", 32}, {"compression", 1},
      {"deepImageState", 1}, {"double", 8}, {"envmap", 1}, {"float", 4}, {"int", 4},
      {"keycode", 28}, {"lineOrder", 1}, {"m33f", 36}, {"m33d", 72}, {"m44f", 64},
      {"m44d", 128}, {"rational", 8}, {"tiledesc", 9}, {"timecode", 8}, {"v2i", 8}, {"v2f", 8},
      {"v2d", 16}, {"v3i", 12}, {"v3f", 12}, {"v3d", 24}};
  // clang-format on
  return sizes;
}

std::uint32_t u32_at(const unsigned char* p) {
  return p[0] | (p[1] << 8) | (p[2] << 16) | (std::uint32_t(p[3]) << 24);
}
std::int32_t i32_at(const unsigned char* p) {
  return static_cast<std::int32_t>(u32_at(p));
}

// One header attribute's value: bytes [begin, begin + size) of the file.
struct Value {
  const unsigned char* data;
  std::size_t size;
};

// Where the C string starting at `pos` ends (its NUL), if it does within max_len characters
// and before `end`.
std::optional<std::size_t> cstring_end(const unsigned char* b, std::size_t pos, std::size_t end,
                                       std::size_t max_len) {
  const std::size_t stop = std::min(end, pos + max_len + 1);
  for (std::size_t i = pos; i < stop; ++i)
    if (b[i] == '\0') return i;
  return std::nullopt;
}

// A channel list is read entry by entry up to an empty name: it must end exactly at its size.
std::optional<std::string> chlist_problem(Value v) {
  std::size_t pos = 0;
  for (int channels = 0; channels <= 1024; ++channels) {
    const auto name_end = cstring_end(v.data, pos, v.size, 255);
    if (!name_end) return "a channel name runs past its attribute";
    if (*name_end == pos)
      return *name_end + 1 == v.size ? std::nullopt
                                     : std::optional<std::string>(
                                           "the channel list is shorter "
                                           "than its declared size");
    pos = *name_end + 1 + 16;  // pixel type, pLinear, 3 reserved, x and y sampling
    if (pos > v.size) return "a channel entry runs past its attribute";
  }
  return "more than 1024 channels";
}

// A string vector is a sequence of (length, characters) filling its size.
std::optional<std::string> stringvector_problem(Value v) {
  std::size_t pos = 0;
  while (pos < v.size) {
    if (v.size - pos < 4) return "a string vector ends inside a length";
    const std::int32_t len = i32_at(v.data + pos);
    pos += 4;
    if (len < 0 || std::size_t(len) > v.size - pos) return "a string vector entry runs past it";
    pos += std::size_t(len);
  }
  return std::nullopt;
}

// What OpenEXR would read differently from the declared size, or allocate past the file.
std::optional<std::string> value_problem(const std::string& type, Value v) {
  const auto fixed = fixed_sizes().find(type);
  if (fixed != fixed_sizes().end())
    return v.size == fixed->second ? std::nullopt
                                   : std::optional<std::string>(
                                         "a " + type + " attribute of " + std::to_string(v.size) +
                                         " bytes, not " + std::to_string(fixed->second));
  if (type == "chlist") return chlist_problem(v);
  if (type == "stringvector") return stringvector_problem(v);
  if (type == "floatvector")
    return v.size % 4 == 0 ? std::nullopt
                           : std::optional<std::string>("a floatvector not a multiple of 4 bytes");
  if (type == "preview") {
    if (v.size < 8) return "a preview attribute shorter than its dimensions";
    const std::uint64_t pixels = std::uint64_t(u32_at(v.data)) * u32_at(v.data + 4);
    return pixels * 4 + 8 == v.size
               ? std::nullopt
               : std::optional<std::string>("a preview image larger than its attribute");
  }
  if (type == "idmanifest") return "a compressed idmanifest attribute (not accepted)";
  return std::nullopt;  // a string, or a type OpenEXR keeps opaque: read as `size` bytes
}

std::optional<std::string> data_window_problem(Value v, int max_side) {
  const std::int64_t width = std::int64_t(i32_at(v.data + 8)) - i32_at(v.data) + 1;
  const std::int64_t height = std::int64_t(i32_at(v.data + 12)) - i32_at(v.data + 4) + 1;
  if (width < 1 || height < 1 || width > max_side || height > max_side)
    return "a data window of " + std::to_string(width) + " x " + std::to_string(height) +
           " pixels; each side must be 1 to " + std::to_string(max_side);
  return std::nullopt;
}

}  // namespace

std::optional<std::string> exr_header_problem(const std::string& bytes, int max_side) {
  if (bytes.size() < 8) return "shorter than an OpenEXR header";
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::size_t end = bytes.size();
  const std::uint32_t version = u32_at(b + 4);
  if ((version & 0xFF) != 2) return "OpenEXR version " + std::to_string(version & 0xFF) + ", not 2";
  if (version & 0x1800) return "a multi-part or deep OpenEXR file; only single-part images";
  const std::size_t max_name = (version & 0x400) ? 255 : 31;
  std::size_t pos = 8;
  for (int count = 0; count <= 1024; ++count) {
    const auto name_end = cstring_end(b, pos, end, max_name);
    if (!name_end) return "a header attribute name is unterminated or too long";
    if (*name_end == pos) return std::nullopt;  // the empty name ends the header
    const std::string name(bytes, pos, *name_end - pos);
    const auto type_end = cstring_end(b, *name_end + 1, end, max_name);
    if (!type_end) return "a header attribute type is unterminated or too long";
    const std::string type(bytes, *name_end + 1, *type_end - *name_end - 1);
    pos = *type_end + 1;
    if (end - pos < 4) return "the header ends inside an attribute";
    const std::int32_t size = i32_at(b + pos);
    pos += 4;
    if (size < 0 || std::size_t(size) > end - pos)
      return "a header attribute declares " + std::to_string(size) +
             " bytes, past the end of the file";
    const Value value{b + pos, std::size_t(size)};
    if (auto problem = value_problem(type, value)) return "attribute " + name + ": " + *problem;
    if (name == "dataWindow" && type == "box2i")
      if (auto problem = data_window_problem(value, max_side)) return *problem;
    pos += value.size;
  }
  return "more than 1024 header attributes";
}

}  // namespace swatchd::server
