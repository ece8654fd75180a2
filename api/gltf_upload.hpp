// The glTF upload: bytes in, validated materials out (docs/upload.md). Only what a swatch needs
// is read: materials, textures, samplers, and images kept as undecoded bytes with the
// bufferViews/buffers they live in; meshes and the rest are dropped unread. No uri can reach a
// server file, and bad values are rejected with their JSON pointer, never clamped.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "api/error.hpp"
#include "api/limits.hpp"
#include "api/material.hpp"
#include "api/sampler.hpp"

namespace swatchd::api {

struct Upload {
  enum class Kind { Glb, GltfJson };
  Kind kind = Kind::GltfJson;
  std::string document;  // the .glb bytes, or the .gltf JSON text
  std::map<std::string, std::string>
      resources;  // multipart parts: filename (= relative uri) -> bytes
};

// Kind from the bytes: GLB magic "glTF" or JSON. Used when the media type does not say.
Upload::Kind sniff_upload_kind(const std::string& bytes);

// Where an image's encoded bytes are; decoding happens only if a requested material samples it.
struct ImageSource {
  std::string mime_type;   // as declared ("image/png", "image/jpeg", or "")
  std::string bytes;       // encoded bytes, copied out of the buffer / data uri / resource
  bool available = false;  // false: referenced resource missing from the upload, or its bytes are
                           // not PNG, JPEG or WebP by magic (bytes then empty; Asset::warnings)
  std::string pointer;     // "/images/3"
};

struct TextureSource {
  int image = -1;    // index into Asset::images, -1 = none; EXT_texture_webp's source if given
  int sampler = -1;  // index into Asset::samplers, -1 = the default SamplerSpec{}
  // The core `source` when EXT_texture_webp gave `image` and is not required: what is sampled
  // when the WebP image is unavailable or cannot be decoded. -1 = none.
  int fallback_image = -1;
};

struct Asset {
  std::vector<Material> materials;  // every material of the upload, in glTF order
  std::vector<TextureSource> textures;
  std::vector<SamplerSpec> samplers;  // glTF samplers, in order
  std::vector<ImageSource> images;
  Warnings warnings;  // asset-level (missing images and buffers, ignored
                      // required extensions)
};

// The extensions a swatch draws, and those that, even when required, only concern what a swatch
// never processes (meshes, animation, lights, metadata): GET /v1/info lists both.
std::vector<std::string> rendered_extensions();
std::vector<std::string> ignorable_required_extensions();

// Parses, validates and extracts. Errors carry the JSON pointer of the offending field.
// Ends with use_fallback_images and drop_unavailable_textures.
Expected<Asset> load_gltf(const Upload& upload, const Limits& limits);

// EXT_texture_webp: a texture whose WebP image is unavailable samples its fallback (the core
// source, when the extension is not required) instead. Idempotent.
void use_fallback_images(Asset& asset);

// Every material texture slot whose texture has no available image (no source, image missing
// from the upload, not PNG/JPEG/WebP, buffer missing) is cleared (texture = -1, the slot's factor
// alone applies) with a material warning "texture_missing" naming the slot and the image.
// Idempotent; call it again after marking more images unavailable (e.g. failed decodes).
void drop_unavailable_textures(Asset& asset);

// Nesting depth of a JSON text ([ and { outside strings), stopping early once over `limit`.
// Returns the depth found (at most limit + 1).
int json_depth(const std::string& text, int limit);

}  // namespace swatchd::api
