// The device buffers of one batch: what every dispatch reads, whichever chunk it renders
// (BatchTables), and each chunk's outputs (Chunk). The integrators (split_sum, monte_carlo)
// fill the outputs; vulkan_renderer.cpp allocates the shared ones and reads the results back.
#pragma once

#include <memory>

#include "compute/batch_plan.hpp"
#include "compute/environment.hpp"
#include "compute/vulkan_device.hpp"

namespace swatchd::compute {

// The three texture buffers of textures.glsl.
struct TextureBuffers {
  std::unique_ptr<Buffer> textures, texels, slots;
};

struct BatchTables {
  const Buffer& materials;
  const PrefilteredEnvironment& env;
  const TextureBuffers& textures;
  const Buffer& lut;    // the GGX table
  const Buffer& sheen;  // the sheen table, or a stand-in for variants that never read it
  // The environment per pixel (environment_table.hpp) for chunks that read it, else null.
  const Buffer* env_table = nullptr;
};

// A chunk of jobs (batch_plan.hpp) with its output buffers; an integrator allocates the ones
// it writes besides `linear` and `display`.
struct Chunk {
  ChunkSpan span;
  std::unique_ptr<Buffer> linear;      // vec4 per pixel (none: split sum writes display only)
  std::unique_ptr<Buffer> display;     // RGBA8 per pixel, when the batch wants display images
  std::unique_ptr<Buffer> truncation;  // split sum
  std::unique_ptr<Buffer> accumulator, moments, batch_sum;  // Monte Carlo
};

// The bindings every swatch kernel reads.
inline std::vector<BufferBinding> table_bindings(const BatchTables& t) {
  return {{Binding::Materials, &t.materials},
          {Binding::EnvTexels, t.env.texels.get()},
          {Binding::EnvLayout, t.env.layout.get()},
          {Binding::Lut, &t.lut},
          {Binding::SheenLut, &t.sheen},
          {Binding::TextureTable, t.textures.textures.get()},
          {Binding::Texels, t.textures.texels.get()},
          {Binding::MaterialSlots, t.textures.slots.get()}};
}

// The workgroup of the swatch kernels: an 8 x 8 tile of pixels of one job.
inline constexpr Workgroup kSwatchWorkgroup{8, 8};

}  // namespace swatchd::compute
