#include "compute/shader_interface.hpp"

#include <algorithm>
#include <map>

namespace swatchd::compute {
namespace {

// From the SPIR-V specification (1.5): opcodes, decorations and a storage class.
constexpr std::uint32_t kMagic = 0x07230203;
constexpr std::uint32_t kOpTypeImage = 25;
constexpr std::uint32_t kOpTypeSampledImage = 27;
constexpr std::uint32_t kOpTypePointer = 32;
constexpr std::uint32_t kOpVariable = 59;
constexpr std::uint32_t kOpDecorate = 71;
constexpr std::uint32_t kDecorationSpecId = 1;
constexpr std::uint32_t kDecorationBlock = 2;
constexpr std::uint32_t kDecorationBinding = 33;
constexpr std::uint32_t kDecorationDescriptorSet = 34;
constexpr std::uint32_t kStorageClassUniformConstant = 0;
constexpr std::uint32_t kStorageClassUniform = 2;
constexpr std::uint32_t kStorageClassStorageBuffer = 12;
constexpr std::uint32_t kDimBuffer = 5;

api::ApiError bad(const std::string& shader, const std::string& why) {
  return api::make_error(api::ErrorCode::Internal, "shader " + shader + ": " + why);
}

}  // namespace

api::Expected<ShaderInterface> read_shader_interface(const std::vector<std::uint32_t>& spirv,
                                                     const std::string& shader) {
  if (spirv.size() < 5 || spirv[0] != kMagic) return bad(shader, "not a SPIR-V module");
  std::map<std::uint32_t, std::uint32_t> binding_of, set_of;  // variable id -> number
  std::map<std::uint32_t, std::uint32_t> storage_of;          // variable id -> storage class
  std::map<std::uint32_t, std::uint32_t> type_of;             // variable id -> pointer type
  std::map<std::uint32_t, std::uint32_t> pointee_of;          // pointer type -> pointee
  std::map<std::uint32_t, std::uint32_t> image_of;            // sampled image -> image type
  std::map<std::uint32_t, bool> sampled_buffer;               // image type -> Dim Buffer, Sampled 1
  std::map<std::uint32_t, bool> block;                        // struct type -> decorated Block
  ShaderInterface out;
  for (std::size_t at = 5; at < spirv.size();) {
    const std::uint32_t opcode = spirv[at] & 0xffffu, words = spirv[at] >> 16;
    if (words == 0 || at + words > spirv.size()) return bad(shader, "truncated SPIR-V");
    const std::uint32_t* op = &spirv[at + 1];
    if (opcode == kOpDecorate && words == 3 && op[1] == kDecorationBlock) {
      block[op[0]] = true;
    } else if (opcode == kOpDecorate && words >= 4) {
      if (op[1] == kDecorationBinding) binding_of[op[0]] = op[2];
      if (op[1] == kDecorationDescriptorSet) set_of[op[0]] = op[2];
      if (op[1] == kDecorationSpecId) out.spec_constants.push_back(op[2]);
    } else if (opcode == kOpVariable && words >= 4) {
      type_of[op[1]] = op[0];
      storage_of[op[1]] = op[2];
    } else if (opcode == kOpTypePointer && words >= 4) {
      pointee_of[op[0]] = op[2];
    } else if (opcode == kOpTypeSampledImage && words >= 3) {
      image_of[op[0]] = op[1];
    } else if (opcode == kOpTypeImage && words >= 8) {
      sampled_buffer[op[0]] = op[2] == kDimBuffer && op[6] == 1;
    }
    at += words;
  }
  for (const auto& [id, binding] : binding_of) {
    if (set_of.count(id) && set_of[id] != 0)
      return bad(shader, "binding " + std::to_string(binding) + " is not in descriptor set 0");
    const std::uint32_t storage = storage_of.count(id) ? storage_of[id] : ~0u;
    if (storage == kStorageClassUniformConstant) {
      const std::uint32_t image = image_of[pointee_of[type_of[id]]];
      if (!sampled_buffer[image])
        return bad(shader, "binding " + std::to_string(binding) + " is not a sampled buffer image");
      out.texel_buffers.push_back(binding);
    } else if (storage == kStorageClassUniform) {
      // SPIR-V 1.3 and later (glslang targets 1.5) put storage buffers in StorageBuffer, so a
      // Uniform block is a uniform buffer; an old-style BufferBlock is refused here.
      if (!block[pointee_of[type_of[id]]])
        return bad(shader, "binding " + std::to_string(binding) + " is not a uniform block");
      out.uniform_buffers.push_back(binding);
    } else if (storage != kStorageClassStorageBuffer) {
      return bad(shader, "binding " + std::to_string(binding) + " is not a storage buffer");
    }
    out.buffers.push_back(binding);
  }
  std::sort(out.buffers.begin(), out.buffers.end());
  std::sort(out.texel_buffers.begin(), out.texel_buffers.end());
  std::sort(out.uniform_buffers.begin(), out.uniform_buffers.end());
  std::sort(out.spec_constants.begin(), out.spec_constants.end());
  if (std::adjacent_find(out.buffers.begin(), out.buffers.end()) != out.buffers.end())
    return bad(shader, "two buffers share a binding number");
  out.spec_constants.erase(std::unique(out.spec_constants.begin(), out.spec_constants.end()),
                           out.spec_constants.end());
  return out;
}

}  // namespace swatchd::compute
