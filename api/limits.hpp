// Every limit the service enforces, in one struct with documented defaults. server/ fills it
// from flags and environment variables (SWATCHD_<NAME>); the README lists them.
#pragma once

#include <cstddef>
#include <cstdint>

namespace swatchd::api {

struct Limits {
  std::size_t max_body_bytes = 64u << 20;        // SWATCHD_MAX_BODY_BYTES: whole request body
  int max_json_depth = 64;                       // SWATCHD_MAX_JSON_DEPTH: glTF JSON nesting
  std::size_t max_image_pixels = 4096u * 4096u;  // SWATCHD_MAX_IMAGE_PIXELS: one decoded image
  std::size_t max_total_pixels = 64u << 20;  // SWATCHD_MAX_TOTAL_PIXELS: all images of a request
  int max_materials = 1024;                  // SWATCHD_MAX_MATERIALS: materials in one upload
  int max_ior_values = 64;                   // SWATCHD_MAX_IOR_VALUES: entries of ior=
  int max_swatches = 256;                    // SWATCHD_MAX_SWATCHES: materials x IORs per request
  std::uint64_t max_output_pixels = 64ull << 20;  // SWATCHD_MAX_OUTPUT_PIXELS: swatches x size^2
  int max_multipart_parts = 64;                   // SWATCHD_MAX_PARTS: parts of a multipart upload
  std::size_t max_environment_bytes =
      32u << 20;                    // SWATCHD_MAX_ENVIRONMENT_BYTES: an uploaded .hdr/.exr
  int max_environment_side = 8192;  // SWATCHD_MAX_ENVIRONMENT_SIDE: its width/height
};

}  // namespace swatchd::api
