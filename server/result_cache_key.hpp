// The content key of a swatch request: SHA-256 over every uploaded byte (the document, each part
// with its name, the environment part), the normalised options (two spellings of one request
// share a key, any change of value does not) and the renderer's version (a new build or driver
// never serves an old image). The result cache and the ETag are named by it.
#pragma once

#include <string>
#include <string_view>

#include "api/options.hpp"
#include "compute/renderer.hpp"
#include "server/swatch_service.hpp"

namespace swatchd::server {

// Incremental SHA-256 (OpenSSL's EVP), as 64 lower-case hex digits.
class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;
  void update(std::string_view bytes);
  void field(std::string_view bytes);  // the length, then the bytes: fields cannot run together
  std::string hex();                   // once, at the end

 private:
  void* ctx_;  // EVP_MD_CTX
};

std::string sha256_hex(std::string_view bytes);

// The options after parsing, one line per option, in the table's order.
std::string normalized_options(const api::SwatchOptions& options);

// "swatchd <version>; <device>; <driver>; build <SHA-256 of the running executable>".
std::string renderer_version(const compute::DeviceInfo& device);

// `environment_identity` names an --env-dir map the options select (its EnvironmentFile::key,
// server/environment_files.hpp), empty for a built-in one or an upload (whose bytes are hashed).
std::string result_key(const SwatchRequest& request, const api::SwatchOptions& options,
                       std::string_view renderer_version, std::string_view environment_identity);

}  // namespace swatchd::server
