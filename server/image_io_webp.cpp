// WebP encoding (image_io.hpp's encode_webp) with libwebp itself. OIIO 2.4's WebP writer is not
// used: it runs every 4-channel image through pow(x, 2.2), unpremultiply and pow(x, 1/2.2) on
// 8-bit values (it takes the pixels for premultiplied), which changes dark colours by one or more
// steps even where alpha is 255, so its "lossless" is not. libwebp's lossless mode with `exact`
// keeps every byte, the colour under alpha 0 included (image_io_webp_test checks).
#include <webp/encode.h>

#include "server/image_io.hpp"

namespace swatchd::server {
namespace {

struct Picture {
  WebPPicture pic;
  WebPMemoryWriter writer;
  Picture() {
    WebPPictureInit(&pic);
    WebPMemoryWriterInit(&writer);
  }
  ~Picture() {
    WebPPictureFree(&pic);
    WebPMemoryWriterClear(&writer);
  }
  Picture(const Picture&) = delete;
  Picture& operator=(const Picture&) = delete;
};

}  // namespace

api::Expected<std::string> encode_webp(const std::uint8_t* rgba, int width, int height, bool alpha,
                                       int quality) {
  if (width <= 0 || height <= 0 || width > WEBP_MAX_DIMENSION || height > WEBP_MAX_DIMENSION ||
      quality < 0 || quality > 100)
    return api::make_error(api::ErrorCode::Internal, "encode_webp: bad size or quality");
  WebPConfig config;
  if (!WebPConfigInit(&config))
    return api::make_error(api::ErrorCode::Internal, "libwebp: version mismatch");
  if (quality == 0) {
    // Level 1 of 0..9, the fast end as png_compression's default: a synthetic 256 px swatch
    // took 43 ms (18.8 kB) at 1, 110 ms (14.4 kB) at 3 and 4.8 s (12.8 kB) at 9 on the 2-core
    // build machine under load.
    WebPConfigLosslessPreset(&config, 1);
    config.exact = 1;  // keep the colour of fully transparent pixels as rendered
  } else {
    config.quality = float(quality);
    config.method = 4;
  }
  Picture p;
  p.pic.use_argb = 1;
  p.pic.width = width;
  p.pic.height = height;
  const int stride = width * 4;
  const bool imported = alpha ? WebPPictureImportRGBA(&p.pic, rgba, stride)
                              : WebPPictureImportRGBX(&p.pic, rgba, stride);
  if (!imported) return api::make_error(api::ErrorCode::Internal, "libwebp: out of memory");
  p.pic.writer = WebPMemoryWrite;
  p.pic.custom_ptr = &p.writer;
  if (!WebPEncode(&config, &p.pic))
    return api::make_error(
        api::ErrorCode::Internal,
        "libwebp: encoding failed (error " + std::to_string(int(p.pic.error_code)) + ")");
  return std::string(reinterpret_cast<const char*>(p.writer.mem), p.writer.size);
}

}  // namespace swatchd::server
