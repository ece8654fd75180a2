// Image encoding (PNG with libdeflate, WebP with libwebp, AVIF with libheif, JPEG and EXR with
// OIIO) and environment decoding (.hdr, .exr), in memory. Formats are chosen by us from magic
// bytes, never auto-detected by OIIO (T7, docs/threats.md). What needs OIIO runs in its module,
// loaded on first use (server/oiio_codecs.hpp).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "api/error.hpp"
#include "api/limits.hpp"
#include "compute/renderer.hpp"

namespace swatchd::server {

// The PNG row filter (PNG 1.2, 6.2), one for every row; the values are the filter type bytes.
enum class PngFilter : std::uint8_t { None = 0, Sub = 1, Up = 2, Paeth = 4 };

// How hard the PNG encoder works: libdeflate's level (0 = stored .. 12 = smallest) and the row
// filter. The default is what api's `png_compression` default maps to (docs/performance.md).
struct PngSettings {
  int level = 1;
  PngFilter filter = PngFilter::Sub;
};

// 8-bit RGBA (straight alpha, sRGB-encoded) -> PNG bytes with an sRGB chunk (image_io_png.cpp).
api::Expected<std::string> encode_png(const std::uint8_t* rgba, int width, int height,
                                      const PngSettings& settings = {});
// 8-bit RGBA (straight alpha, sRGB-encoded) -> WebP (image_io_webp.cpp): lossless when
// `quality` is 0, else lossy at 1..100. `alpha` false drops the alpha channel (opaque images).
api::Expected<std::string> encode_webp(const std::uint8_t* rgba, int width, int height, bool alpha,
                                       int quality);
// 8-bit RGBA -> AVIF (image_io_avif.cpp: libheif's AV1 encoder), lossy at `quality` 1..100.
api::Expected<std::string> encode_avif(const std::uint8_t* rgba, int width, int height, bool alpha,
                                       int quality);
// 8-bit RGBA -> baseline JPEG at `quality` 1..100; the alpha byte is skipped (opaque images).
api::Expected<std::string> encode_jpeg(const std::uint8_t* rgba, int width, int height,
                                       int quality);
// Linear float RGBA (premultiplied) -> OpenEXR bytes (half float, ZIP compression).
api::Expected<std::string> encode_exr(const float* rgba, int width, int height);

// A Radiance .hdr or OpenEXR environment, by magic bytes, within the limits. `key` names the
// content for the prefilter cache.
api::Expected<std::shared_ptr<compute::EnvironmentImage>> decode_environment(
    const std::string& bytes, const api::Limits& limits, const std::string& key);

// Decoded float image (for tests and tools): PNG/EXR/JPEG from memory, any channel count -> RGBA.
struct DecodedImage {
  int width = 0, height = 0, channels = 0;
  std::vector<float> pixels;  // width * height * channels, as stored (PNG: 0..1 sRGB values)
};
api::Expected<DecodedImage> decode_image(const std::string& bytes);

// FNV-1a 64-bit, hex: a content key for caches.
std::string content_hash(const std::string& bytes);

}  // namespace swatchd::server
