#include "server/image_io.hpp"

#include "server/exr_header.hpp"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <optional>

namespace swatchd::server {
namespace {

using OIIO::Filesystem::IOMemReader;
using OIIO::Filesystem::IOVecOutput;

api::Expected<std::string> encode(const char* fake_name, const OIIO::ImageSpec& spec,
                                  OIIO::TypeDesc data_type, const void* data,
                                  OIIO::stride_t xstride = OIIO::AutoStride) {
  std::vector<unsigned char> bytes;
  IOVecOutput proxy(bytes);
  auto out = OIIO::ImageOutput::create(fake_name, &proxy);
  if (!out)
    return api::make_error(api::ErrorCode::Internal,
                           "no OIIO writer for " + std::string(fake_name));
  if (!out->open(fake_name, spec) || !out->write_image(data_type, data, xstride) || !out->close())
    return api::make_error(api::ErrorCode::Internal, "encoding failed: " + out->geterror());
  return std::string(bytes.begin(), bytes.end());
}

// OIIO 2.4's IOMemReader checks a read's end against the buffer by adding the offset, as
// unsigned, to the size, so a negative offset (OpenEXR seeks to whatever its line offset table
// says) copies from before the buffer: found by the environment fuzz target as a heap overflow
// (docs/fuzzing.md, finding 5). This one refuses to seek outside the bytes and reads only
// inside them.
class BoundedMemReader final : public IOMemReader {
 public:
  using IOMemReader::IOMemReader;
  bool seek(int64_t offset) override {
    if (offset < 0 || offset > int64_t(m_buf.size())) return false;
    m_pos = offset;
    return true;
  }
  size_t read(void* buf, size_t size) override {
    const size_t n = pread(buf, size, m_pos);
    m_pos += int64_t(n);
    return n;
  }
  size_t pread(void* buf, size_t size, int64_t offset) override {
    if (offset < 0 || offset >= int64_t(m_buf.size())) return 0;
    const size_t n = std::min(size, size_t(int64_t(m_buf.size()) - offset));
    std::memcpy(buf, m_buf.data() + offset, n);
    return n;
  }
};

}  // namespace

api::Expected<std::string> encode_exr(const float* rgba, int width, int height) {
  OIIO::ImageSpec spec(width, height, 4, OIIO::TypeDesc::HALF);
  spec.attribute("oiio:ColorSpace", "Linear");
  spec.attribute("compression", "zip");
  spec.attribute("DateTime", "");  // OIIO stamps the write time otherwise: same render, other bytes
  return encode("swatch.exr", spec, OIIO::TypeDesc::FLOAT, rgba);
}

api::Expected<std::string> encode_jpeg(const std::uint8_t* rgba, int width, int height,
                                       int quality) {
  OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
  spec.attribute("compression", "jpeg:" + std::to_string(quality));
  spec.attribute("DateTime", "");  // as for EXR: the same render gives the same bytes
  return encode("swatch.jpg", spec, OIIO::TypeDesc::UINT8, rgba, 4);  // RGB of each RGBA pixel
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
  OIIO::ImageSpec config;
  config.attribute("limits:channels", 16);
  config.attribute(
      "limits:imagesize_MB",
      int(limits.max_environment_side) * int(limits.max_environment_side / 2) * 16 / (1 << 20) + 1);
  MemoryImageInput opened = open_image_in_memory(bytes, name, config);
  using Failure = MemoryImageInput::Failure;
  // OIIO 2.4's create() with an IOProxy already checks the bytes: it finds no reader for a
  // truncated or corrupt file, so this is the client's bad file, not a missing plugin.
  if (opened.failure == Failure::NoReader)
    return api::make_error(api::ErrorCode::InvalidOption,
                           "environment: the file could not be decoded (its header is not a valid "
                           "Radiance .hdr / OpenEXR header)",
                           field);
  if (opened.failure == Failure::NoProxy)
    return api::make_error(api::ErrorCode::Internal, "the OIIO reader takes no IOProxy");
  if (opened.failure == Failure::Open)
    return api::make_error(api::ErrorCode::InvalidOption,
                           "environment: the file could not be decoded (" + opened.error + ")",
                           field);
  const OIIO::ImageSpec& spec = opened.spec;
  OIIO::ImageInput* in = opened.in.get();
  if (spec.width < 2 || spec.height < 1 || spec.width > limits.max_environment_side ||
      spec.height > limits.max_environment_side || spec.nchannels < 3 || spec.depth > 1)
    return api::make_error(api::ErrorCode::LimitExceeded,
                           "environment: " + std::to_string(spec.width) + "x" +
                               std::to_string(spec.height) + " with " +
                               std::to_string(spec.nchannels) +
                               " channels; need an RGB equirectangular map of at most " +
                               std::to_string(limits.max_environment_side) + " per side",
                           field);
  std::vector<float> all(std::size_t(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, all.data()))
    return api::make_error(
        api::ErrorCode::InvalidOption,
        "environment: reading the pixels failed (" + in->geterror().substr(0, 120) + ")", field);
  auto img = std::make_shared<compute::EnvironmentImage>();
  img->width = spec.width;
  img->height = spec.height;
  img->key = key;
  img->rgb.resize(std::size_t(spec.width) * spec.height * 3);
  for (std::size_t i = 0; i < std::size_t(spec.width) * spec.height; ++i)
    for (int c = 0; c < 3; ++c) img->rgb[i * 3 + c] = all[i * spec.nchannels + c];
  return img;
}

api::Expected<DecodedImage> decode_image(const std::string& bytes) {
  const char* name = nullptr;
  if (bytes.rfind("\x89PNG", 0) == 0)
    name = "image.png";
  else if (bytes.size() >= 4 && std::memcmp(bytes.data(), "\x76\x2f\x31\x01", 4) == 0)
    name = "image.exr";
  else if (bytes.rfind("\xff\xd8\xff", 0) == 0)
    name = "image.jpg";
  if (!name) return api::make_error(api::ErrorCode::InvalidOption, "not a PNG, EXR or JPEG");
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);  // return PNG alpha as stored (straight)
  MemoryImageInput opened = open_image_in_memory(bytes, name, config);
  if (opened.failure != MemoryImageInput::Failure::None)
    return api::make_error(api::ErrorCode::InvalidOption, "image could not be opened");
  const OIIO::ImageSpec& spec = opened.spec;
  OIIO::ImageInput* in = opened.in.get();
  DecodedImage out;
  out.width = spec.width, out.height = spec.height, out.channels = spec.nchannels;
  out.pixels.resize(std::size_t(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, out.pixels.data()))
    return api::make_error(api::ErrorCode::InvalidOption, "image could not be read");
  return out;
}

MemoryImageInput open_image_in_memory(const std::string& bytes, const char* name,
                                      const OIIO::ImageSpec& config) {
  MemoryImageInput r;
  r.proxy = std::make_unique<BoundedMemReader>(bytes.data(), bytes.size());
  r.in = OIIO::ImageInput::create(name, false, &config, r.proxy.get());
  if (!r.in) {
    (void)OIIO::geterror();  // clear the thread's pending error
    r.failure = MemoryImageInput::Failure::NoReader;
  } else if (!r.in->set_ioproxy(r.proxy.get())) {
    r.failure = MemoryImageInput::Failure::NoProxy;
  } else if (!r.in->open(name, r.spec, config)) {
    r.failure = MemoryImageInput::Failure::Open;
    r.error = r.in->geterror().substr(0, 120);
  }
  return r;
}

std::string content_hash(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace swatchd::server
