// Every limit the service enforces, in one struct; its initialisers are the defaults. The flag,
// the SWATCHD_* variable and the help of each are its row in api/option_table.hpp.
#pragma once

#include <cstddef>
#include <cstdint>

namespace swatchd::api {

struct Limits {
  std::size_t max_body_bytes = 64u << 20;         // the whole request body
  int max_json_depth = 64;                        // glTF JSON nesting
  std::size_t max_image_pixels = 4096u * 4096u;   // one decoded image
  std::size_t max_total_pixels = 64u << 20;       // all images of a request
  int max_materials = 1024;                       // materials in one upload
  int max_ior_values = 64;                        // entries of ior=
  int max_swatches = 256;                         // materials x IORs per request
  std::uint64_t max_output_pixels = 64ull << 20;  // swatches x size^2
  int max_multipart_parts = 64;                   // parts of a multipart upload
  std::size_t max_environment_bytes = 32u << 20;  // an uploaded .hdr/.exr
  int max_environment_side = 8192;                // its width/height
  // Rendered answers kept by the result cache: in memory (0: none), and in --result-cache-dir.
  std::uint64_t result_cache_bytes = 64ull << 20;
  std::uint64_t result_cache_disk_bytes = 1ull << 30;
};

}  // namespace swatchd::api
