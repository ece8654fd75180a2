#include "api/buffer_reader.hpp"

#include "api/base64.hpp"

namespace swatchd::api::upload {
namespace {

Err read_buffer(const json& b, std::size_t i, bool is_glb, BufferInfo& out) {
  const std::string p = at("/buffers", i);
  const json* len = member(b, "byteLength");
  if (len == nullptr) return invalid(at(p, "byteLength"), "byteLength is required");
  SWATCHD_TRY(as_uint(*len, at(p, "byteLength"), "byteLength", UINT64_MAX, out.byte_length));
  if (out.byte_length < 1) {
    return invalid(at(p, "byteLength"), "byteLength = 0 is below the minimum 1");
  }
  if (const json* uri = member(b, "uri")) {
    if (!uri->is_string()) return invalid(at(p, "uri"), "uri = " + show(*uri) + " is not a string");
    out.uri = uri->get<std::string>();
    SWATCHD_TRY(check_uri(out.uri, at(p, "uri"), false, out.uri_info));
    out.source = out.uri_info.is_data ? BufferInfo::Source::Data : BufferInfo::Source::External;
  } else if (is_glb && i == 0) {
    out.source = BufferInfo::Source::GlbBin;
  }
  return std::nullopt;
}

// The bytes a needed buffer's source holds (not yet cut to byteLength); `missing` when its part
// is not in the upload.
Err source_bytes(const Upload& upload, const GlbParts& glb, std::size_t i, BufferInfo& b,
                 std::string_view& bytes, bool& missing) {
  const std::string p = at("/buffers", i);
  missing = false;
  switch (b.source) {
    case BufferInfo::Source::None:
      return invalid(at(p, "uri"), "buffer " + std::to_string(i) +
                                       " has no uri; only the first buffer of a GLB may omit it");
    case BufferInfo::Source::GlbBin:
      if (!glb.has_bin) {
        return invalid(p, "buffer 0 refers to the GLB BIN chunk, but the GLB has none");
      }
      bytes = glb.bin;
      return std::nullopt;
    case BufferInfo::Source::Data: {
      auto decoded = base64_decode(std::string_view(b.uri).substr(b.uri_info.payload_offset));
      if (!decoded) return invalid(at(p, "uri"), "the data: uri holds invalid base64");
      b.decoded = std::move(*decoded);
      bytes = b.decoded;
      return std::nullopt;
    }
    case BufferInfo::Source::External:
      if (const std::string* res = find_resource(upload, b.uri_info)) {
        bytes = *res;
      } else {
        missing = true;
      }
      return std::nullopt;
  }
  return std::nullopt;
}

Warning missing_buffer(const BufferInfo& b, std::size_t i, bool needed) {
  const std::string head = "buffer " + std::to_string(i) + " (\"" + show_uri(b.uri) + "\") ";
  const std::string pointer = at(at("/buffers", i), "uri");
  if (!needed) {
    return Warning{
        "mesh_buffers_not_needed",
        head + "is not in the upload; only meshes use it, and a swatch does not need meshes",
        pointer};
  }
  return Warning{"image_buffer_missing",
                 head + "is not in the upload; the images in it are unavailable", pointer};
}

}  // namespace

Err read_buffers(const json* buffers, bool is_glb, std::vector<BufferInfo>& out) {
  out.assign(count_of(buffers), BufferInfo{});
  for (std::size_t i = 0; i < out.size(); ++i) {
    SWATCHD_TRY(read_buffer((*buffers)[i], i, is_glb, out[i]));
  }
  return std::nullopt;
}

Err resolve_buffer_bytes(const Upload& upload, const GlbParts& glb, std::vector<BufferInfo>& buf,
                         Warnings& warnings) {
  for (std::size_t i = 0; i < buf.size(); ++i) {
    BufferInfo& b = buf[i];
    if (!b.needed) {
      if (b.source == BufferInfo::Source::External &&
          find_resource(upload, b.uri_info) == nullptr) {
        warnings.push_back(missing_buffer(b, i, false));
      }
      continue;
    }
    std::string_view bytes;
    bool missing = false;
    SWATCHD_TRY(source_bytes(upload, glb, i, b, bytes, missing));
    if (missing) {
      warnings.push_back(missing_buffer(b, i, true));
      continue;
    }
    if (bytes.size() < b.byte_length) {
      return invalid(at(at("/buffers", i), "byteLength"),
                     "byteLength = " + std::to_string(b.byte_length) +
                         " but the buffer data has only " + std::to_string(bytes.size()) +
                         " bytes");
    }
    b.bytes = bytes.substr(0, static_cast<std::size_t>(b.byte_length));
    b.available = true;
  }
  return std::nullopt;
}

}  // namespace swatchd::api::upload
