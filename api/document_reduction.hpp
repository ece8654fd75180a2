// Internal to the upload reader: the reduced document tinygltf parses as a second, independent
// structural check (api/gltf_tinygltf.hpp). It keeps asset, the extension lists, materials,
// textures, samplers and images, with only the bufferViews and buffers images live in
// (re-indexed); every uri the uploader wrote is replaced by an internal key, so tinygltf's url
// decoding and path joining never run on upload text.
#pragma once

#include <string_view>
#include <vector>

#include "api/buffer_reader.hpp"
#include "api/gltf_tinygltf.hpp"
#include "api/image_reader.hpp"
#include "api/json_read.hpp"

namespace swatchd::api::upload {

// The top-level members of the uploaded document a swatch reads (nullptr when absent).
struct TopLevel {
  const json* asset = nullptr;
  const json *materials = nullptr, *textures = nullptr, *samplers = nullptr, *images = nullptr,
             *views = nullptr, *buffers = nullptr, *used = nullptr, *required = nullptr;
};

struct ReducedDocument {
  json document;
  std::vector<std::string_view> buffers;  // bytes of the reduced document's buffer N
};

ReducedDocument reduce_document(const TopLevel& top, const std::vector<ImageInfo>& img,
                                const std::vector<BufferInfo>& buf);

// Runs tinygltf on it; its refusal is InvalidGltf, a count that differs from what the reader
// found is Internal. Returns the images tinygltf loaded (bufferView bytes, copied).
Expected<std::vector<gltf_detail::TinyImage>> cross_check_with_tinygltf(
    const ReducedDocument& reduced, std::size_t materials, std::size_t textures,
    std::size_t images);

}  // namespace swatchd::api::upload
