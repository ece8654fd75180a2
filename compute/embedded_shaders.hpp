// The GLSL sources of compute/shaders, embedded at build time by cmake/embed_shaders.cmake.
#pragma once

#include <vector>

namespace swatchd::compute {

struct EmbeddedShader {
  const char* name;    // file name, e.g. "swatch.comp"
  const char* source;  // its text
};

const std::vector<EmbeddedShader>& embedded_shaders();

}  // namespace swatchd::compute
