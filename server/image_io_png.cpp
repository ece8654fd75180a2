// PNG encoding (image_io.hpp's encode_png): 8-bit RGBA rows, each with the Sub filter (or the
// one asked for), deflated by libdeflate into one IDAT, framed as IHDR, sRGB, IDAT, IEND.
// libdeflate at a low level is several times faster than zlib (what libpng and OIIO use) for
// about the same size: docs/performance.md measures both on real swatches.
#include <libdeflate.h>

#include <cstdlib>
#include <cstring>
#include <memory>

#include "server/image_io.hpp"

namespace swatchd::server {
namespace {

void put_u32(std::string& out, std::uint32_t v) {
  const char b[4] = {char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
  out.append(b, 4);
}

// Length, type, data and the CRC of type + data.
void put_chunk(std::string& out, const char* type, const void* data, std::size_t n) {
  put_u32(out, std::uint32_t(n));
  const std::size_t start = out.size();
  out.append(type, 4);
  if (n) out.append(static_cast<const char*>(data), n);
  put_u32(out, libdeflate_crc32(0, out.data() + start, n + 4));
}

int paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

// One row filtered with `type` (PNG 1.2, 6.2) into out[0] = type, out[1..] = bytes.
void filter_row(PngFilter type, const std::uint8_t* row, const std::uint8_t* prev, std::size_t n,
                std::uint8_t* out) {
  constexpr std::size_t bpp = 4;
  out[0] = std::uint8_t(type);
  std::uint8_t* o = out + 1;
  switch (type) {
    case PngFilter::None:
      std::memcpy(o, row, n);
      break;
    case PngFilter::Sub:
      std::memcpy(o, row, bpp);
      for (std::size_t i = bpp; i < n; ++i) o[i] = std::uint8_t(row[i] - row[i - bpp]);
      break;
    case PngFilter::Up:
      for (std::size_t i = 0; i < n; ++i) o[i] = std::uint8_t(row[i] - (prev ? prev[i] : 0));
      break;
    case PngFilter::Paeth:
      for (std::size_t i = 0; i < n; ++i) {
        const int a = i >= bpp ? row[i - bpp] : 0, b = prev ? prev[i] : 0;
        const int c = prev && i >= bpp ? prev[i - bpp] : 0;
        o[i] = std::uint8_t(row[i] - paeth(a, b, c));
      }
      break;
  }
}

struct CompressorDeleter {
  void operator()(libdeflate_compressor* c) const { libdeflate_free_compressor(c); }
};

}  // namespace

api::Expected<std::string> encode_png(const std::uint8_t* rgba, int width, int height,
                                      const PngSettings& settings) {
  if (width <= 0 || height <= 0 || settings.level < 0 || settings.level > 12)
    return api::make_error(api::ErrorCode::Internal, "encode_png: bad size or level");
  const std::size_t row_bytes = std::size_t(width) * 4;
  const std::size_t filtered_bytes = (row_bytes + 1) * std::size_t(height);
  // Uninitialised (every byte is written below): zeroing 16 MB for a sheet costs milliseconds.
  std::unique_ptr<std::uint8_t[]> filtered(new std::uint8_t[filtered_bytes]);
  for (int y = 0; y < height; ++y)
    filter_row(settings.filter, rgba + y * row_bytes, y ? rgba + (y - 1) * row_bytes : nullptr,
               row_bytes, filtered.get() + y * (row_bytes + 1));

  std::unique_ptr<libdeflate_compressor, CompressorDeleter> compressor(
      libdeflate_alloc_compressor(settings.level));
  if (!compressor) return api::make_error(api::ErrorCode::Internal, "libdeflate: out of memory");
  const std::size_t bound = libdeflate_zlib_compress_bound(compressor.get(), filtered_bytes);
  std::string out;
  out.append("\x89PNG\r\n\x1a\n", 8);
  std::uint8_t ihdr[13] = {};
  for (int i = 0; i < 4; ++i) {
    ihdr[i] = std::uint8_t(std::uint32_t(width) >> (24 - 8 * i));
    ihdr[4 + i] = std::uint8_t(std::uint32_t(height) >> (24 - 8 * i));
  }
  ihdr[8] = 8;  // bit depth
  ihdr[9] = 6;  // colour type: RGBA (straight alpha); compression, filter, interlace are 0
  put_chunk(out, "IHDR", ihdr, sizeof ihdr);
  // The bytes are sRGB-encoded by the display pass, and the chunk says so (intent: perceptual).
  const std::uint8_t srgb = 0;
  put_chunk(out, "sRGB", &srgb, 1);

  std::unique_ptr<std::uint8_t[]> deflated(new std::uint8_t[bound]);
  const std::size_t n = libdeflate_zlib_compress(compressor.get(), filtered.get(), filtered_bytes,
                                                 deflated.get(), bound);
  if (n == 0) return api::make_error(api::ErrorCode::Internal, "libdeflate: output over its bound");
  out.reserve(out.size() + n + 24);
  put_chunk(out, "IDAT", deflated.get(), n);
  put_chunk(out, "IEND", nullptr, 0);
  return out;
}

}  // namespace swatchd::server
