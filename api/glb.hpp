// Internal to the upload reader: the GLB container (threat T3, docs/threats.md), checked with
// exact, overflow-free arithmetic before anything reads a chunk. tinygltf never sees a GLB.
#pragma once

#include <string>
#include <string_view>

#include "api/error.hpp"

namespace swatchd::api::upload {

struct GlbParts {
  std::string_view json;  // the JSON chunk without its trailing NUL padding
  bool has_bin = false;
  std::string_view bin;
};

// Header, then chunks: one JSON chunk first, at most one BIN chunk right after it, unknown
// chunks skipped. Every violation is MalformedUpload naming the chunk and its byte offset.
// The views point into `glb`, so a temporary is refused at compile time.
Expected<GlbParts> parse_glb(const std::string& glb);
Expected<GlbParts> parse_glb(std::string&&) = delete;

}  // namespace swatchd::api::upload
