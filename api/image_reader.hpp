// Internal to the upload reader: /images. Structure and uri safety first, with each bufferView
// range checked against its buffer (threat T4, docs/threats.md); later the encoded bytes, copied
// and never decoded, with only PNG, JPEG and WebP by magic passed on (T6, T7).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "api/buffer_reader.hpp"
#include "api/gltf_tinygltf.hpp"
#include "api/gltf_upload.hpp"
#include "api/json_read.hpp"
#include "api/uri_policy.hpp"

namespace swatchd::api::upload {

struct ImageInfo {
  bool via_buffer_view = false;
  int buffer_view = -1;
  std::uint64_t offset = 0, length = 0;
  int buffer = -1;
  std::string uri;
  UriInfo uri_info;
  std::string mime;
};

// Exactly one of uri and bufferView; a bufferView lies inside its buffer (overflow-free), and
// that buffer is marked needed.
Err read_images(const json* images, const json* views, std::vector<BufferInfo>& buf,
                std::vector<ImageInfo>& out);

// One ImageSource per image: bufferView bytes as tinygltf loaded them, data: uris decoded,
// parts looked up. Missing ones are warnings (image_missing), so are bytes that are not PNG,
// JPEG or WebP (image_format_unsupported) and a mimeType that contradicts them.
Err image_sources(const Upload& upload, const std::vector<ImageInfo>& img,
                  const std::vector<BufferInfo>& buf,
                  const std::vector<gltf_detail::TinyImage>& loaded, std::vector<ImageSource>& out,
                  Warnings& warnings);

}  // namespace swatchd::api::upload
