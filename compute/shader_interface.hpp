// What a compiled kernel declares to the host, read from its SPIR-V decorations: the buffers it
// binds (descriptor set 0: storage buffers, uniform texel buffers and uniform buffers) and the
// specialization constants it takes. The device
// layer builds pipeline layouts from this and checks each dispatch against it, so no list of
// bindings or buffer count is written by hand.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "api/error.hpp"

namespace swatchd::compute {

struct ShaderInterface {
  std::vector<std::uint32_t> buffers;  // binding numbers, ascending
  // Those of `buffers` that the shader reads as a uniform texel buffer (`samplerBuffer`, read
  // with texelFetch as RGBA32F), ascending; the others are storage buffers. lavapipe fetches
  // texels with vector gathers but reads storage buffers lane by lane (docs/performance.md).
  std::vector<std::uint32_t> texel_buffers;
  // Those of `buffers` declared as a uniform block (std140), ascending: small records read at
  // the same index by every invocation, which lavapipe loads once, not lane by lane.
  std::vector<std::uint32_t> uniform_buffers;
  std::vector<std::uint32_t> spec_constants;  // SpecId values, ascending
};

// Fails (Internal) on a malformed module, a descriptor set other than 0, or a binding that is
// neither a storage buffer, a sampled buffer image nor a uniform block: the descriptor kinds the
// kernels use.
api::Expected<ShaderInterface> read_shader_interface(const std::vector<std::uint32_t>& spirv,
                                                     const std::string& shader);

}  // namespace swatchd::compute
