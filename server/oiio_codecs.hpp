// The image codecs that need OpenImageIO (EXR and JPEG out; .hdr/.exr environments, PNG/JPEG/WebP
// textures and test images in), kept in a module of their own, libswatchd-oiio.so
// (server/oiio/), which a process loads on its first use of one. OpenImageIO brings about 250
// shared libraries (OpenCV, GDAL, FFmpeg, OpenVDB ...): linked into swatchd, every `swatchd
// serve` and every render worker paid about 0.35 s of CPU in the dynamic loader and their static
// constructors before main, though a worker needs them only for an --env-dir map and serve only
// for textures, uploaded maps and EXR/JPEG output (docs/performance.md). The functions of
// image_io.hpp and texture_decode.hpp that need it call through this table; its formats are
// still chosen by magic bytes, and their sizes checked, before the module sees a byte.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "api/error.hpp"
#include "api/limits.hpp"
#include "compute/renderer.hpp"
#include "server/image_io.hpp"
#include "server/texture_decode.hpp"

namespace swatchd::server {

// What the module exports (its one symbol, kOiioCodecsSymbol, returns it). The module is built
// from this tree with the same compiler, so C++ types cross the boundary unchanged.
struct OiioCodecs {
  int version;  // kOiioCodecsVersion: a module of another build is refused
  api::Expected<std::string> (*encode_exr)(const float* rgba, int width, int height);
  api::Expected<std::string> (*encode_jpeg)(const std::uint8_t* rgba, int width, int height,
                                            int quality);
  // `name` ("environment.hdr" / ".exr") picks the reader; limits bound what it may decode.
  api::Expected<std::shared_ptr<compute::EnvironmentImage>> (*decode_environment)(
      const std::string& bytes, const char* name, const api::Limits& limits,
      const std::string& key);
  api::Expected<DecodedImage> (*decode_image)(const std::string& bytes);
  // `name` ("texture.png" / ".jpg" / ".webp") picks the reader; `format` names it in reasons.
  DecodedTexture (*decode_texture)(const std::string& bytes, const char* name, const char* format,
                                   std::size_t max_pixels, int max_side);
};
inline constexpr int kOiioCodecsVersion = 1;
inline constexpr const char* kOiioCodecsSymbol = "swatchd_oiio_codecs";
inline constexpr const char* kOiioModuleName = "libswatchd-oiio.so";

// The table, from the module loaded on the first call (thread-safe; later calls return the
// same). The module is found by the executable's run path: the build folder, or
// <prefix>/lib/swatchd once installed. An Internal error, every time, if it cannot be loaded.
api::Expected<const OiioCodecs*> oiio_codecs();

// Loads the module on a thread of its own, so that the first request that needs it does not
// wait for the loader: once `ready()` says true (serve: a render worker is ready, so the load
// takes no CPU from the workers' start), or never if `stop` is set first. At normal priority:
// dlopen holds the loader's locks while the module's libraries run their constructors, and a
// thread starved while holding them stalls every thread that starts a thread meanwhile (a
// nice-19 load kept serve's HTTP pool from starting for over 2 minutes beside 6 busy
// processes). Join it before exit.
std::thread preload_oiio_codecs(std::function<bool()> ready, const std::atomic<bool>& stop);

}  // namespace swatchd::server
