#include "compute/tonemap_pass.hpp"

#include <array>
#include <chrono>

#include "api/srgb.hpp"
#include "compute/gpu_encoding.hpp"

namespace swatchd::compute {
namespace {

constexpr Workgroup kTonemapWorkgroup{256, 1};
constexpr std::uint32_t kRowGroups = 1024;  // workgroups per row of the 2D dispatch

struct TonemapPush {
  std::array<float, 4> matte_color;
  std::uint32_t count, row_pitch;
  std::int32_t tonemap, matte;
};

}  // namespace

api::Status run_tonemap(Device& device, const RenderSettings& s, const std::vector<Chunk>& chunks,
                        RenderResult& result) {
  auto tonemap = device.kernel("tonemap.comp", {}, {kTonemapWorkgroup, sizeof(TonemapPush), {}});
  if (!tonemap) return tonemap.error();
  const std::size_t pixels = std::size_t(s.size) * s.size;
  const std::uint32_t pitch = kRowGroups * kTonemapWorkgroup.x;
  std::vector<Dispatch> pass;
  for (const Chunk& c : chunks) {
    const std::uint32_t count = std::uint32_t(c.span.count * pixels);
    TonemapPush push{};
    if (s.background.kind == api::Background::Kind::Color)
      for (int i = 0; i < 3; ++i) push.matte_color[i] = api::srgb_decode(s.background.srgb[i]);
    push.count = count;
    push.row_pitch = pitch;
    push.tonemap = tonemap_code(s.tonemap);
    push.matte = matte_code(s.background);
    pass.push_back({*tonemap,
                    {{Binding::Linear, c.linear.get()}, {Binding::Display, c.display.get()}},
                    push_bytes(push),
                    kRowGroups,
                    groups_for(count, pitch),
                    1u});
  }
  const auto t0 = std::chrono::steady_clock::now();
  if (auto st = device.run(pass); !st) return st;
  result.tonemap_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  result.dispatches += int(pass.size());
  return api::ok_status();
}

}  // namespace swatchd::compute
