// Fuzz target environment: an uploaded environment map through server::decode_environment (magic
// bytes, OIIO's .hdr/.exr reader opened in memory, size and channel limits). The limits are
// smaller than the service's defaults (256 per side) so that a valid header cannot make one input
// decode megapixels: the checks are the same code, only the numbers differ.
#include <string>

#include "api/limits.hpp"
#include "server/image_io.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace swatchd;
  api::Limits limits;
  limits.max_environment_side = 256;
  limits.max_environment_bytes = 1u << 20;
  auto env = server::decode_environment(fuzz::bytes(data, size), limits, "fuzz");
  if (!env) fuzz::expect_not_internal(env.error(), "decode_environment");
  if (env) {  // what the renderer will read: width x height RGB floats
    const auto& img = **env;
    if (img.rgb.size() != std::size_t(img.width) * img.height * 3) __builtin_trap();
  }
  return 0;
}
