// Internal to the upload reader: /buffers. Every buffer's structure and uri are checked (an unsafe
// uri is refused even where a swatch would not read it); bytes are resolved only for buffers an
// image lives in, from the GLB BIN chunk, a data: uri or a multipart part, never from a disk.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "api/glb.hpp"
#include "api/gltf_upload.hpp"
#include "api/json_read.hpp"
#include "api/uri_policy.hpp"

namespace swatchd::api::upload {

struct BufferInfo {
  std::uint64_t byte_length = 0;
  enum class Source { None, GlbBin, Data, External } source = Source::None;
  std::string uri;
  UriInfo uri_info;
  bool needed = false;     // an image lives in it
  bool available = false;  // bytes resolved
  std::string decoded;     // data: uri bytes
  std::string_view bytes;  // exactly byte_length bytes when available
};

// byteLength >= 1, uri a string that check_uri accepts; the first buffer of a GLB may omit it.
Err read_buffers(const json* buffers, bool is_glb, std::vector<BufferInfo>& out);

// Bytes for each needed buffer. A part missing from the upload is a warning
// (image_buffer_missing; mesh_buffers_not_needed when no image needs it), never an error.
Err resolve_buffer_bytes(const Upload& upload, const GlbParts& glb, std::vector<BufferInfo>& buf,
                         Warnings& warnings);

}  // namespace swatchd::api::upload
