// AVIF encoding (image_io.hpp's encode_avif) with libheif and its AV1 encoder (libaom in
// Debian). OIIO 2.4 reads AVIF through libheif but its writer takes no IOProxy, so it would need
// a temporary file; libheif writes to memory.
#include <libheif/heif.h>

#include <cstring>
#include <memory>

#include "server/image_io.hpp"

namespace swatchd::server {
namespace {

struct ContextDeleter {
  void operator()(heif_context* c) const { heif_context_free(c); }
};
struct EncoderDeleter {
  void operator()(heif_encoder* e) const { heif_encoder_release(e); }
};
struct ImageDeleter {
  void operator()(heif_image* i) const { heif_image_release(i); }
};

api::ApiError heif_failure(const char* step, const heif_error& e) {
  return api::make_error(api::ErrorCode::Internal, std::string("libheif: ") + step + " failed (" +
                                                       (e.message ? e.message : "") + ")");
}

heif_error append(heif_context*, const void* data, size_t size, void* userdata) {
  static_cast<std::string*>(userdata)->append(static_cast<const char*>(data), size);
  return heif_error{heif_error_Ok, heif_suberror_Unspecified, "ok"};
}

}  // namespace

api::Expected<std::string> encode_avif(const std::uint8_t* rgba, int width, int height, bool alpha,
                                       int quality) {
  if (width <= 0 || height <= 0 || quality < 1 || quality > 100)
    return api::make_error(api::ErrorCode::Internal, "encode_avif: bad size or quality");
  std::unique_ptr<heif_context, ContextDeleter> ctx(heif_context_alloc());
  heif_encoder* raw_encoder = nullptr;
  heif_error e = heif_context_get_encoder_for_format(ctx.get(), heif_compression_AV1, &raw_encoder);
  if (e.code != heif_error_Ok) return heif_failure("finding an AV1 encoder", e);
  std::unique_ptr<heif_encoder, EncoderDeleter> encoder(raw_encoder);
  if (e = heif_encoder_set_lossy_quality(encoder.get(), quality); e.code != heif_error_Ok)
    return heif_failure("setting the quality", e);
  // libaom's speed (0 slowest .. 9): a synthetic 256 px swatch at quality 90 took 500 ms at 4
  // (2.8 kB), 58 ms at 6 (3.1 kB) and 28 ms at 9 (5.9 kB) on the 2-core build machine under
  // load. A libheif without the knob keeps its own default.
  (void)heif_encoder_set_parameter_integer(encoder.get(), "speed", 6);

  heif_image* raw_image = nullptr;
  const heif_chroma chroma = alpha ? heif_chroma_interleaved_RGBA : heif_chroma_interleaved_RGB;
  if (e = heif_image_create(width, height, heif_colorspace_RGB, chroma, &raw_image);
      e.code != heif_error_Ok)
    return heif_failure("creating the image", e);
  std::unique_ptr<heif_image, ImageDeleter> image(raw_image);
  if (e = heif_image_add_plane(image.get(), heif_channel_interleaved, width, height, 8);
      e.code != heif_error_Ok)
    return heif_failure("adding the plane", e);
  int stride = 0;
  std::uint8_t* plane = heif_image_get_plane(image.get(), heif_channel_interleaved, &stride);
  const int channels = alpha ? 4 : 3;
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* src = rgba + std::size_t(y) * width * 4;
    std::uint8_t* dst = plane + std::size_t(y) * stride;
    if (alpha) {
      std::memcpy(dst, src, std::size_t(width) * 4);
    } else {
      for (int x = 0; x < width; ++x) std::memcpy(dst + x * channels, src + x * 4, 3);
    }
  }
  // The bytes are sRGB-encoded: say so (primaries BT.709, transfer sRGB), as the PNG's sRGB chunk.
  heif_color_profile_nclx* nclx = heif_nclx_color_profile_alloc();
  nclx->color_primaries = heif_color_primaries_ITU_R_BT_709_5;
  nclx->transfer_characteristics = heif_transfer_characteristic_IEC_61966_2_1;
  nclx->matrix_coefficients = heif_matrix_coefficients_ITU_R_BT_601_6;
  nclx->full_range_flag = 1;
  e = heif_image_set_nclx_color_profile(image.get(), nclx);
  heif_nclx_color_profile_free(nclx);
  if (e.code != heif_error_Ok) return heif_failure("setting the colour profile", e);

  if (e = heif_context_encode_image(ctx.get(), image.get(), encoder.get(), nullptr, nullptr);
      e.code != heif_error_Ok)
    return heif_failure("encoding", e);
  std::string out;
  heif_writer writer{};
  writer.writer_api_version = 1;
  writer.write = append;
  if (e = heif_context_write(ctx.get(), &writer, &out); e.code != heif_error_Ok)
    return heif_failure("writing", e);
  return out;
}

}  // namespace swatchd::server
