// Internal to api/: the one place tinygltf runs. gltf_upload.cpp hands it a document that has
// already been depth-checked, validated and reduced, in which every buffer uri is an internal key
// ("swatchd-buffer-N") and no uri written by the uploader survives. tinygltf loads those buffers
// through file-system callbacks that serve only the in-memory table below (nothing can reach the
// disk: TINYGLTF_NO_FS is defined, so tinygltf's own disk callbacks are not even compiled), and
// its image loader is a stub that copies the encoded bytes of bufferView images and decodes
// nothing.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace swatchd::api::gltf_detail {

// The reduced document's buffer N is served under buffer_key(N); `bytes` must be exactly its
// byteLength long and must outlive the call.
std::string buffer_key(std::size_t index);

struct TinyImage {
  bool from_buffer_view = false;  // the stub loader was called for it
  std::string bytes;              // encoded bytes (bufferView images only)
};

struct TinyResult {
  bool ok = false;
  std::string error;  // short and sanitised (printable ASCII, one line, capped)
  std::size_t materials = 0, textures = 0, samplers = 0;
  std::vector<TinyImage> images;  // one per image of the reduced document
};

// Fresh tinygltf::TinyGLTF per call; never throws (catch(...) inside).
TinyResult run_tinygltf(const std::string& reduced_json,
                        const std::vector<std::string_view>& buffers);

// Printable ASCII only, first line, at most `max` characters: safe to put in an error detail.
std::string sanitize_text(std::string_view text, std::size_t max = 160);

}  // namespace swatchd::api::gltf_detail
