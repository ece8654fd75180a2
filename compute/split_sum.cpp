#include "compute/split_sum.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <thread>

#include "api/srgb.hpp"

#include "compute/gpu_encoding.hpp"
#include "compute/lookup_tables.hpp"

namespace swatchd::compute {
namespace {

// swatch.comp's push constants; the backdrop, tone mapper and matte are its constants.
struct SwatchPush {
  std::int32_t size, job_base, aa_grid, transmission_samples;
  std::int32_t bounces, pad0, pad1, pad2;
  std::array<float, 4> matte_color;  // OUTPUT_DISPLAY: as tonemap_pass.cpp sets it
  std::array<float, 4> env_frame;    // environment_frame(): world -> the map's frame
};

// Compiles the variants a few at once, one thread per core: on lavapipe each is a
// single-threaded LLVM compile, and a batch of new variants would otherwise wait for them in
// turn. Errors are left to the caller's own device.kernel() call (failures are not cached).
void compile_variants(Device& device, const std::vector<Defines>& variants,
                      const KernelSpec& spec) {
  if (variants.size() < 2) return;
  const std::size_t threads =
      std::min<std::size_t>(variants.size(), std::max(1u, std::thread::hardware_concurrency()));
  std::atomic<std::size_t> next{0};
  std::vector<std::thread> pool;
  for (std::size_t i = 0; i < threads; ++i)
    pool.emplace_back([&] {
      for (std::size_t j = next++; j < variants.size(); j = next++)
        (void)device.kernel("swatch.comp", variants[j], spec);
    });
  for (std::thread& t : pool) t.join();
}

Defines chunk_defines(const RenderSettings& s, const BatchTables& t, const Chunk& c) {
  Defines defines = kernel_defines(s.model, c.span);
  if (s.quality.lighting == api::Lighting::Draft) defines["LIGHTING_DRAFT"] = "1";
  if (!c.linear) defines["OUTPUT_DISPLAY"] = "1";  // display pixels only: written here
  if (t.env_table != nullptr && reads_environment_table(s, c.span)) defines["ENV_TABLE"] = "1";
  return defines;
}

}  // namespace

bool reads_environment_table(const RenderSettings& s, const ChunkSpan& chunk) {
  if (s.quality.integrator != api::Integrator::SplitSum || std::clamp(s.quality.aa, 1, 8) != 1)
    return false;
  for (const char* moves : {"TEXTURE_NORMAL", "TEXTURE_CLEARCOAT_NORMAL", "FEATURE_ANISOTROPY"})
    if (chunk.features.count(moves) > 0) return false;
  return true;
}

api::Status render_split_sum(Device& device, const RenderSettings& s, const BatchTables& t,
                             std::vector<Chunk>& chunks, RenderResult& result) {
  const std::size_t pixels = std::size_t(s.size) * s.size;
  const int aa = std::clamp(s.quality.aa, 1, 8);
  const int bounces = std::clamp(s.quality.bounces, 1, 256);
  const int paths = split_sum_paths(s.quality.transmission_samples, aa, bounces);
  // The backdrop, tone mapper and matte are the kernel's constants (bindings.glsl): lavapipe
  // would otherwise run the code of every one of them for every pixel, masked.
  SpecValues constants = lookup_table_sizes();
  constants[SpecConstant::Background] = background_code(s.background);
  constants[SpecConstant::Tonemap] = tonemap_code(s.tonemap);
  constants[SpecConstant::Matte] = matte_code(s.background);
  const KernelSpec spec{kSwatchWorkgroup, sizeof(SwatchPush), constants};
  std::vector<Defines> variants;
  for (const Chunk& c : chunks) variants.push_back(chunk_defines(s, t, c));
  compile_variants(device, variants, spec);
  std::vector<Dispatch> pass;
  for (std::size_t i = 0; i < chunks.size(); ++i) {
    Chunk& c = chunks[i];
    auto truncation = device.create_buffer(c.span.count * pixels * sizeof(float));
    if (!truncation) return truncation.error();
    c.truncation = std::move(*truncation);
    const bool display = !c.linear;
    auto kernel = device.kernel("swatch.comp", variants[i], spec);
    if (!kernel) return kernel.error();
    std::vector<BufferBinding> buffers = table_bindings(t);
    if (display)
      buffers.push_back({Binding::Display, c.display.get()});
    else
      buffers.push_back({Binding::Linear, c.linear.get()});
    buffers.push_back({Binding::Truncation, c.truncation.get()});
    if (variants[i].count("ENV_TABLE") > 0) buffers.push_back({Binding::EnvTable, t.env_table});
    SwatchPush push{s.size, int(c.span.first), aa, paths, bounces, 0, 0, 0};
    push.env_frame = environment_frame(s);
    if (s.background.kind == api::Background::Kind::Color)
      for (int i = 0; i < 3; ++i) push.matte_color[i] = api::srgb_decode(s.background.srgb[i]);
    pass.push_back({*kernel, std::move(buffers), push_bytes(push),
                    groups_for(s.size, kSwatchWorkgroup.x), groups_for(s.size, kSwatchWorkgroup.y),
                    std::uint32_t(c.span.count)});
  }
  result.dispatches += int(pass.size());
  return device.run(pass);
}

}  // namespace swatchd::compute
