#include "compute/split_sum.hpp"

#include <algorithm>
#include <array>

#include "api/srgb.hpp"

#include "compute/gpu_encoding.hpp"
#include "compute/lookup_tables.hpp"

namespace swatchd::compute {
namespace {

struct SwatchPush {
  std::int32_t size, job_base, background, aa_grid;
  std::int32_t transmission_samples, bounces, pad0, pad1;
  std::array<float, 4> matte_color;  // OUTPUT_DISPLAY: as tonemap_pass.cpp sets them
  std::int32_t tonemap, matte, pad2, pad3;
  std::array<float, 4> env_frame;  // environment_frame(): world -> the map's frame
};

}  // namespace

api::Status render_split_sum(Device& device, const RenderSettings& s, const BatchTables& t,
                             std::vector<Chunk>& chunks, RenderResult& result) {
  const std::size_t pixels = std::size_t(s.size) * s.size;
  const int aa = std::clamp(s.quality.aa, 1, 8);
  const int bounces = std::clamp(s.quality.bounces, 1, 256);
  const int paths = split_sum_paths(s.quality.transmission_samples, aa, bounces);
  const KernelSpec spec{kSwatchWorkgroup, sizeof(SwatchPush), lookup_table_sizes()};
  std::vector<Dispatch> pass;
  for (Chunk& c : chunks) {
    auto truncation = device.create_buffer(c.span.count * pixels * sizeof(float));
    if (!truncation) return truncation.error();
    c.truncation = std::move(*truncation);
    Defines defines = kernel_defines(s.model, c.span);
    if (s.quality.lighting == api::Lighting::Draft) defines["LIGHTING_DRAFT"] = "1";
    const bool display = !c.linear;  // the chunk wants display pixels only: write them here
    if (display) defines["OUTPUT_DISPLAY"] = "1";
    auto kernel = device.kernel("swatch.comp", defines, spec);
    if (!kernel) return kernel.error();
    std::vector<BufferBinding> buffers = table_bindings(t);
    if (display)
      buffers.push_back({Binding::Display, c.display.get()});
    else
      buffers.push_back({Binding::Linear, c.linear.get()});
    buffers.push_back({Binding::Truncation, c.truncation.get()});
    SwatchPush push{
        s.size, int(c.span.first),       background_code(s.background), aa, paths, bounces, 0, 0,
        {},     tonemap_code(s.tonemap), matte_code(s.background)};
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
