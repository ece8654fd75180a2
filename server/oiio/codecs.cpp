// libswatchd-oiio.so: OpenImageIO's side of server/oiio_codecs.hpp, every call into OIIO that
// swatchd makes. Built as a module (CMakeLists.txt) and loaded on first use; it exports one
// symbol, the table. The callers have checked magic bytes and declared sizes already; every
// reader here opens the bytes in memory (open_in_memory), never a file.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "server/oiio_codecs.hpp"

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

// Encoded bytes opened in memory with the reader for `name`'s extension. OIIO 2.4 ignores the
// IOProxy handed to ImageInput::create(name, false, &config, &proxy), and only set_ioproxy keeps
// open() from reading a file called `name` from the server's working directory. `bytes` must
// outlive the result.
struct MemoryInput {
  enum class Failure { None, NoReader, NoProxy, Open };
  std::unique_ptr<IOMemReader> proxy;    // outlives `in` (destroyed after it)
  std::unique_ptr<OIIO::ImageInput> in;  // open when failure == None
  OIIO::ImageSpec spec;
  Failure failure = Failure::None;
  std::string error;  // OIIO's message when the header could not be read (at most 120 chars)
};

MemoryInput open_in_memory(const std::string& bytes, const char* name,
                           const OIIO::ImageSpec& config) {
  MemoryInput r;
  r.proxy = std::make_unique<BoundedMemReader>(bytes.data(), bytes.size());
  r.in = OIIO::ImageInput::create(name, false, &config, r.proxy.get());
  if (!r.in) {
    (void)OIIO::geterror();  // clear the thread's pending error
    r.failure = MemoryInput::Failure::NoReader;
  } else if (!r.in->set_ioproxy(r.proxy.get())) {
    r.failure = MemoryInput::Failure::NoProxy;
  } else if (!r.in->open(name, r.spec, config)) {
    r.failure = MemoryInput::Failure::Open;
    r.error = r.in->geterror().substr(0, 120);
  }
  return r;
}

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
    const std::string& bytes, const char* name, const api::Limits& limits, const std::string& key) {
  const std::string field = "environment";
  OIIO::ImageSpec config;
  config.attribute("limits:channels", 16);
  config.attribute(
      "limits:imagesize_MB",
      int(limits.max_environment_side) * int(limits.max_environment_side / 2) * 16 / (1 << 20) + 1);
  MemoryInput opened = open_in_memory(bytes, name, config);
  using Failure = MemoryInput::Failure;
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
  MemoryInput opened = open_in_memory(bytes, name, config);
  if (opened.failure != MemoryInput::Failure::None)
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

DecodedTexture decode_texture(const std::string& bytes, const char* name, const char* format,
                              std::size_t max_pixels, int max_side) {
  DecodedTexture out;
  const auto fail = [&](const char* code, std::string why) {
    out.ok = false;
    out.code = code;
    out.reason = std::move(why);
    out.rgba.clear();
    return out;
  };
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);  // straight alpha, as stored
  config.attribute("limits:channels", 8);
  config.attribute("limits:imagesize_MB",
                   int(std::min<std::size_t>(max_pixels * 8 / (1u << 20) + 1, 1u << 20)));
  MemoryInput opened = open_in_memory(bytes, name, config);
  using Failure = MemoryInput::Failure;
  if (opened.failure == Failure::NoReader)
    return fail("texture_undecodable", std::string("no ") + format + " decoder");
  if (opened.failure == Failure::NoProxy)
    return fail("texture_undecodable", "the decoder takes no IOProxy");
  if (opened.failure == Failure::Open)
    return fail("texture_undecodable", "the header could not be read (" + opened.error + ")");
  const OIIO::ImageSpec& spec = opened.spec;
  OIIO::ImageInput* in = opened.in.get();
  const std::string size = std::to_string(spec.width) + "x" + std::to_string(spec.height);
  if (spec.width < 1 || spec.height < 1 || spec.depth > 1 || spec.nchannels < 1)
    return fail("texture_undecodable",
                "not a 2D image (" + size + ", " + std::to_string(spec.nchannels) + " channels)");
  out.declared_width = spec.width, out.declared_height = spec.height;
  if (spec.width > max_side || spec.height > max_side ||
      std::size_t(spec.width) * std::size_t(spec.height) > max_pixels)
    return fail("texture_too_large", "declares " + size + "; the limit is " +
                                         std::to_string(max_pixels) + " pixels and " +
                                         std::to_string(max_side) + " per side");
  const int nch = spec.nchannels;
  const std::size_t n = std::size_t(spec.width) * std::size_t(spec.height);
  out.width = spec.width, out.height = spec.height;
  out.rgba.resize(n * 4);
  if (nch == 4) {  // straight into the result
    if (!in->read_image(0, 0, 0, 4, OIIO::TypeDesc::UINT8, out.rgba.data()))
      return fail("texture_undecodable",
                  "the pixels could not be decoded (" + in->geterror().substr(0, 120) + ")");
  } else {
    std::vector<std::uint8_t> raw(n * std::size_t(nch));
    if (!in->read_image(0, 0, 0, nch, OIIO::TypeDesc::UINT8, raw.data()))
      return fail("texture_undecodable",
                  "the pixels could not be decoded (" + in->geterror().substr(0, 120) + ")");
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint8_t* s = &raw[i * std::size_t(nch)];
      std::uint8_t* d = &out.rgba[i * 4];
      if (nch == 1)
        d[0] = d[1] = d[2] = s[0], d[3] = 255;
      else if (nch == 2)
        d[0] = d[1] = d[2] = s[0], d[3] = s[1];
      else if (nch == 3)
        d[0] = s[0], d[1] = s[1], d[2] = s[2], d[3] = 255;
      else
        d[0] = s[0], d[1] = s[1], d[2] = s[2], d[3] = s[3];
    }
  }
  in->close();
  out.ok = true;
  return out;
}

constexpr OiioCodecs kCodecs{kOiioCodecsVersion, encode_exr,   encode_jpeg,
                             decode_environment, decode_image, decode_texture};

}  // namespace
}  // namespace swatchd::server

extern "C" __attribute__((visibility("default"))) const swatchd::server::OiioCodecs*
swatchd_oiio_codecs() {
  return &swatchd::server::kCodecs;
}
