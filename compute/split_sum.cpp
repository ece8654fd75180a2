#include "compute/split_sum.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cstring>
#include <thread>

#include "api/srgb.hpp"

#include "compute/gpu_encoding.hpp"
#include "compute/lookup_tables.hpp"

namespace swatchd::compute {
namespace {

// swatch.comp's push constants; the backdrop, tone mapper, matte, anti-aliasing grid and
// segment class are its constants.
struct SwatchPush {
  std::int32_t size, job_base, segment_base, transmission_samples;
  std::int32_t bounces, pad0, pad1, pad2;
  std::array<float, 4> matte_color;  // OUTPUT_DISPLAY: as tonemap_pass.cpp sets it
  std::array<float, 4> env_frame;    // environment_frame(): world -> the map's frame
};

// Compiles the variants a few at once, one thread per core: on lavapipe each is a
// single-threaded LLVM compile, and a batch of new variants would otherwise wait for them in
// turn. Errors are left to the caller's own device.kernel() call (failures are not cached).
struct Variant {
  Defines defines;
  KernelSpec spec;
};
void compile_variants(Device& device, const std::vector<Variant>& variants) {
  if (variants.size() < 2) return;
  const std::size_t threads =
      std::min<std::size_t>(variants.size(), std::max(1u, std::thread::hardware_concurrency()));
  std::atomic<std::size_t> next{0};
  std::vector<std::thread> pool;
  for (std::size_t i = 0; i < threads; ++i)
    pool.emplace_back([&] {
      for (std::size_t j = next++; j < variants.size(); j = next++)
        (void)device.kernel("swatch.comp", variants[j].defines, variants[j].spec);
    });
  for (std::thread& t : pool) t.join();
}

// The workgroup: kSegmentsPerGroup segments of kSegmentWidth pixels (lavapipe's 8 lanes).
constexpr std::uint32_t kSegmentWidth = 8;
constexpr std::uint32_t kSegmentsPerGroup = 8;
constexpr std::uint32_t kMaxGroups = 65535;  // Vulkan's guaranteed maxComputeWorkGroupCount
// The smallest chunk (swatches of one variant) whose segments are shaded by class: measured, one
// swatch rendered 3.4 ms by class against 3.0 as Edge alone, a batch of 64 2.2 against 2.5 ms per
// swatch (bench_swatches, idle, 2026-12-21).
constexpr std::size_t kClassesFrom = 8;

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
  // The backdrop, tone mapper, matte and anti-aliasing grid are the kernel's constants
  // (bindings.glsl): lavapipe would otherwise run the code of every one of them for every
  // pixel, masked. So is the class of segments a dispatch shades (batch_plan.hpp).
  SpecValues constants = lookup_table_sizes();
  constants[SpecConstant::Background] = background_code(s.background);
  constants[SpecConstant::Tonemap] = tonemap_code(s.tonemap);
  constants[SpecConstant::Matte] = matte_code(s.background);
  constants[SpecConstant::AaGrid] = aa;
  // Segment classes pay two more dispatches per chunk and, for a variant not compiled yet, two
  // more pipelines: used for chunks of kClassesFrom swatches or more, where the shading they
  // skip outweighs both (docs/performance.md); a smaller chunk shades every segment as Edge.
  const auto classified = [aa](const Chunk& c) { return aa == 1 && c.span.count >= kClassesFrom; };
  std::vector<std::uint32_t> codes;  // the classified plan's, then the Edge-only plan's
  std::vector<SegmentRun> classes_runs, edge_runs;
  for (const bool classify : {true, false}) {
    if (std::none_of(chunks.begin(), chunks.end(),
                     [&](const Chunk& c) { return classified(c) == classify; }))
      continue;
    SegmentPlan plan = plan_segments(s.size, int(kSegmentWidth), int(kSegmentsPerGroup), classify);
    for (SegmentRun& run : plan.runs) run.first += std::uint32_t(codes.size());
    codes.insert(codes.end(), plan.codes.begin(), plan.codes.end());
    (classify ? classes_runs : edge_runs) = std::move(plan.runs);
  }
  auto segment_buffer = device.create_buffer(codes.size() * sizeof(std::uint32_t));
  if (!segment_buffer) return segment_buffer.error();
  std::memcpy((*segment_buffer)->data(), codes.data(), codes.size() * sizeof(std::uint32_t));
  const auto runs_of = [&](const Chunk& c) -> const std::vector<SegmentRun>& {
    return classified(c) ? classes_runs : edge_runs;
  };
  const Workgroup workgroup{kSegmentWidth, kSegmentsPerGroup};
  std::vector<Variant> variants;  // per chunk, per run of its segments, in that order
  for (const Chunk& c : chunks)
    for (const SegmentRun& run : runs_of(c)) {
      constants[SpecConstant::Segments] = std::int32_t(run.kind);
      variants.push_back({chunk_defines(s, t, c), {workgroup, sizeof(SwatchPush), constants}});
    }
  compile_variants(device, variants);
  std::size_t next_variant = 0;
  std::vector<Dispatch> pass;
  for (Chunk& c : chunks) {
    auto truncation = device.create_buffer(c.span.count * pixels * sizeof(float));
    if (!truncation) return truncation.error();
    c.truncation = std::move(*truncation);
    const bool display = !c.linear;
    for (const SegmentRun& run : runs_of(c)) {
      const Variant& v = variants[next_variant++];
      auto kernel = device.kernel("swatch.comp", v.defines, v.spec);
      if (!kernel) return kernel.error();
      std::vector<BufferBinding> buffers = table_bindings(t);
      if (display)
        buffers.push_back({Binding::Display, c.display.get()});
      else
        buffers.push_back({Binding::Linear, c.linear.get()});
      buffers.push_back({Binding::Truncation, c.truncation.get()});
      buffers.push_back({Binding::Segments, segment_buffer->get()});
      if (v.defines.count("ENV_TABLE") > 0) buffers.push_back({Binding::EnvTable, t.env_table});
      SwatchPush push{s.size, int(c.span.first), 0, paths, bounces, 0, 0, 0};
      push.env_frame = environment_frame(s);
      if (s.background.kind == api::Background::Kind::Color)
        for (int k = 0; k < 3; ++k) push.matte_color[k] = api::srgb_decode(s.background.srgb[k]);
      const std::uint32_t groups = run.count / kSegmentsPerGroup;
      for (std::uint32_t g = 0; g < groups; g += kMaxGroups) {
        push.segment_base = std::int32_t(run.first + g * kSegmentsPerGroup);
        pass.push_back({*kernel, buffers, push_bytes(push), std::min(kMaxGroups, groups - g), 1,
                        std::uint32_t(c.span.count)});
      }
    }
  }
  result.dispatches += int(pass.size());
  const api::Status status = device.run(pass);
  device.recycle(std::move(*segment_buffer));
  return status;
}

}  // namespace swatchd::compute
