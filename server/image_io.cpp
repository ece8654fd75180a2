#include "server/image_io.hpp"

#include "server/exr_header.hpp"

#include <cstring>

#include "server/oiio_codecs.hpp"

namespace swatchd::server {

api::Expected<std::string> encode_exr(const float* rgba, int width, int height) {
  auto codecs = oiio_codecs();
  if (!codecs) return codecs.error();
  return (*codecs)->encode_exr(rgba, width, height);
}

api::Expected<std::string> encode_jpeg(const std::uint8_t* rgba, int width, int height,
                                       int quality) {
  auto codecs = oiio_codecs();
  if (!codecs) return codecs.error();
  return (*codecs)->encode_jpeg(rgba, width, height, quality);
}

api::Expected<std::shared_ptr<compute::EnvironmentImage>> decode_environment(
    const std::string& bytes, const api::Limits& limits, const std::string& key) {
  const std::string field = "environment";
  if (bytes.size() > limits.max_environment_bytes)
    return api::make_error(api::ErrorCode::PayloadTooLarge,
                           "environment: " + std::to_string(bytes.size()) +
                               " bytes, over the limit of " +
                               std::to_string(limits.max_environment_bytes),
                           field);
  const char* name = nullptr;
  if (bytes.rfind("#?RADIANCE", 0) == 0 || bytes.rfind("#?RGBE", 0) == 0)
    name = "environment.hdr";
  else if (bytes.size() >= 4 && std::memcmp(bytes.data(), "\x76\x2f\x31\x01", 4) == 0)
    name = "environment.exr";
  if (!name)
    return api::make_error(api::ErrorCode::InvalidOption,
                           "environment: not a Radiance .hdr (#?RADIANCE) or OpenEXR file; only "
                           "those two formats are accepted, detected by their magic bytes",
                           field);
  if (name == std::string("environment.exr")) {
    if (auto problem = exr_header_problem(bytes, limits.max_environment_side))
      return api::make_error(api::ErrorCode::InvalidOption,
                             "environment: not a valid OpenEXR header (" + *problem + ")", field);
  }
  auto codecs = oiio_codecs();
  if (!codecs) return codecs.error();
  return (*codecs)->decode_environment(bytes, name, limits, key);
}

api::Expected<DecodedImage> decode_image(const std::string& bytes) {
  auto codecs = oiio_codecs();
  if (!codecs) return codecs.error();
  return (*codecs)->decode_image(bytes);
}

std::string content_hash(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace swatchd::server
