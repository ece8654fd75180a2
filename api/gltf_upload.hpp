// The glTF upload: bytes in, validated materials out. Only what a swatch needs is processed:
// materials, textures, samplers, images (kept as undecoded byte sources), and the
// bufferViews/buffers images live in. Meshes, accessors, animations, skins, nodes are dropped
// before tinygltf ever sees the document, so a .gltf sent without the .bin that only its meshes
// use still yields swatches (with a warning).
//
// Safety (threats T1-T7 of shared/research/reliability.md): no uri can read a server file
// (tinygltf's file-system callbacks are replaced; absolute, relative-escaping, percent-encoded
// escapes and any scheme but data: are rejected); JSON depth is pre-scanned; GLB chunk lengths
// and image bufferView ranges are validated before anything reads them; no image is decoded here.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "api/error.hpp"
#include "api/limits.hpp"
#include "api/material.hpp"

namespace swatchd::api {

struct Upload {
  enum class Kind { Glb, GltfJson };
  Kind kind = Kind::GltfJson;
  std::string document;                          // the .glb bytes, or the .gltf JSON text
  std::map<std::string, std::string> resources;  // multipart parts: filename (= relative uri) -> bytes
};

// Kind from the bytes: GLB magic "glTF" or JSON. Used when the media type does not say.
Upload::Kind sniff_upload_kind(const std::string& bytes);

// Where an image's encoded bytes are; decoding happens only if a requested material samples it.
struct ImageSource {
  std::string mime_type;  // as declared ("image/png", "image/jpeg", or "")
  std::string bytes;      // encoded bytes, copied out of the buffer / data uri / resource
  bool available = false; // false: referenced resource missing from the upload, or its bytes are
                          // neither PNG nor JPEG by magic (bytes then empty; see Asset::warnings)
  std::string pointer;    // "/images/3"
};

struct TextureSource {
  int image = -1;    // index into Asset::images, -1 = none
  int sampler = -1;  // index into glTF samplers, -1 = default
};

struct Asset {
  std::vector<Material> materials;  // every material of the upload, in glTF order
  std::vector<TextureSource> textures;
  std::vector<ImageSource> images;
  Warnings warnings;                // asset-level (missing mesh buffers, ignored extensions)
};

// Parses, validates and extracts. Errors carry the JSON pointer of the offending field.
Expected<Asset> load_gltf(const Upload& upload, const Limits& limits);

// Nesting depth of a JSON text ([ and { outside strings), stopping early once over `limit`.
// Returns the depth found (at most limit + 1).
int json_depth(const std::string& text, int limit);

}  // namespace swatchd::api
