// Request-body helpers of the HTTP server, kept free of httplib so they can be tested alone:
// media types, the multipart boundary check, and the collector that turns multipart parts into
// an api::Upload (threat T12, docs/threats.md: parts are counted and sized as
// they arrive, and the first broken rule aborts the read).
//
// Multipart layout of POST /v1/swatches:
//   part "gltf"         the .gltf JSON or the .glb (kind sniffed from the bytes), exactly one
//   part "environment"  an .hdr / .exr map (at most Limits::max_environment_bytes), optional
//   any other part      a resource the glTF refers to, keyed by its filename, which must equal
//                       the relative uri used in the glTF ("textures/a.png")
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "api/error.hpp"
#include "api/gltf_upload.hpp"
#include "api/limits.hpp"

namespace swatchd::server {

// "Model/GLTF+JSON; charset=utf-8" -> "model/gltf+json" (lower case, no parameters, trimmed).
std::string media_type(std::string_view content_type);

// The boundary parameter of a multipart Content-Type, unquoted; an error when it is missing,
// empty, longer than RFC 2046's 70 characters or holds characters RFC 2046 does not allow.
api::Expected<std::string> multipart_boundary(std::string_view content_type);

struct MultipartUpload {
  api::Upload upload;
  std::optional<std::string> environment_bytes;
};

class MultipartCollector {
 public:
  static constexpr const char* kGltfPart = "gltf";
  static constexpr const char* kEnvironmentPart = "environment";

  explicit MultipartCollector(const api::Limits& limits) : limits_(limits) {}

  // A new part starts. false: stop reading, error() says why.
  bool on_part(const std::string& name, const std::string& filename);
  // Bytes of the current part. false: stop reading, error() says why.
  bool on_data(const char* data, std::size_t size);
  // After the whole body was read: the upload, or why it is not one.
  api::Expected<MultipartUpload> finish();

  const std::optional<api::ApiError>& error() const { return error_; }
  int parts() const { return parts_; }

 private:
  enum class Target { None, Gltf, Environment, Resource };
  bool fail(api::ApiError error);

  const api::Limits& limits_;
  MultipartUpload out_;
  bool have_gltf_ = false;
  int parts_ = 0;
  Target target_ = Target::None;
  std::string* sink_ = nullptr;
  std::optional<api::ApiError> error_;
};

}  // namespace swatchd::server
