// Fuzz target texture: a glTF image's bytes through server::decode_texture_rgba8 (PNG/JPEG magic,
// the PNG IHDR read by hand, the declared-size check before decoding, OIIO in memory, channel
// expansion to RGBA8), then downscale_rgba8 on what it decoded. Limits are small (256 x 256
// pixels) so a valid header cannot make one input decode megapixels.
#include <string>

#include "server/texture_decode.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace swatchd;
  const auto tex = server::decode_texture_rgba8(fuzz::bytes(data, size), 256 * 256, 256);
  if (!tex.ok) return 0;
  if (tex.rgba.size() != std::size_t(tex.width) * tex.height * 4) __builtin_trap();
  int nw = 0, nh = 0;
  server::fit_within(tex.width, tex.height, 16, nw, nh);
  const auto small = server::downscale_rgba8(tex.rgba, tex.width, tex.height, nw, nh, true);
  if (small.size() != std::size_t(nw) * nh * 4) __builtin_trap();
  return 0;
}
