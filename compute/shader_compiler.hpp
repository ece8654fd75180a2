// GLSL -> SPIR-V at run time with the glslang library. Sources and #include files come from the
// shaders embedded in the binary (compute/shaders/), never from the disk.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "api/error.hpp"

namespace swatchd::compute {

// Preprocessor defines of a variant. A std::map keeps them sorted, so the variant key built
// from them is canonical: two define sets give the same key only if they are equal.
using Defines = std::map<std::string, std::string>;

// "swatch.comp|LUT_SIZE=65|MODEL_PHYSICAL=1": the pipeline cache key. Names and values may not
// contain '|' or '=' (checked), so distinct variants never collide.
std::string variant_key(const std::string& shader, const Defines& defines);

// Compiles an embedded compute shader; the error carries glslang's info log.
api::Expected<std::vector<std::uint32_t>> compile_compute_shader(const std::string& shader,
                                                                 const Defines& defines);

// Compiles an empty compute shader, so that glslang builds its built-in symbol tables (about
// 0.2 s of one core, once per process) before a request needs a variant compiled.
api::Status warm_shader_compiler();

}  // namespace swatchd::compute
