// Benchmark helpers (not a test): the roofline of docs/performance.md. The roof is lavapipe's
// measured FMA rate (fma_probe.comp on a fresh device with the measured render's threads); the work
// is the split-sum kernel's floating-point operations per shaded pixel, counted statically in the
// SPIR-V of the plain variant (every arithmetic instruction once, weighted by its components; a
// fused multiply-add is 2 FLOPs, a dot product of n 2n - 1, a transcendental 1). Straight-line code
// counts once, both sides of a branch count, so it is an estimate of the order of the work, stated
// as such.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "compute/bindings.hpp"
#include "compute/shader_compiler.hpp"
#include "compute/vulkan_device.hpp"

namespace bench {

struct Roofline {
  double gflops = 0;            // measured FMA rate
  double flops_per_pixel = 0;   // static count, plain variant
  double flops_per_swatch = 0;  // x 256 x 256
  double roofline_ms = 0;       // flops_per_swatch / rate
};

// FLOPs of the SPIR-V module, each arithmetic instruction once.
inline double spirv_flops(const std::vector<std::uint32_t>& words) {
  std::map<std::uint32_t, int> width;   // type id -> float components (0: not float)
  std::map<std::uint32_t, int> result;  // result id -> its type's float components
  std::uint32_t glsl_std = 0;
  double flops = 0;
  for (std::size_t i = 5; i < words.size();) {
    const std::uint32_t op = words[i] & 0xFFFF, n = words[i] >> 16;
    if (n == 0) break;
    const std::uint32_t* w = &words[i];
    if (op == 22 && n >= 3) width[w[1]] = 1;                                  // OpTypeFloat
    if (op == 23 && n >= 4) width[w[1]] = width.count(w[2]) ? int(w[3]) : 0;  // OpTypeVector
    if (op == 11) glsl_std = w[1];                                            // OpExtInstImport
    const auto components = [&]() { return n >= 3 && width.count(w[1]) ? width[w[1]] : 0; };
    switch (op) {
      case 127:  // OpFNegate
      case 129:  // OpFAdd
      case 131:  // OpFSub
      case 133:  // OpFMul
      case 136:  // OpFDiv
      case 141:  // OpFMod
      case 142:  // OpVectorTimesScalar
        flops += components();
        break;
      case 148:  // OpDot: n multiplies, n - 1 adds
        if (n >= 5 && result.count(w[3])) flops += 2 * result[w[3]] - 1;
        break;
      case 12:  // OpExtInst: GLSL.std.450 Fma (50) counts 2 per component, the others 1
        if (n >= 5 && w[3] == glsl_std) flops += components() * (w[4] == 50 ? 2 : 1);
        break;
      default:
        break;
    }
    if (n >= 3 && width.count(w[1])) result[w[2]] = width[w[1]];
    i += n;
  }
  return flops;
}

// `threads`: lavapipe threads of the probe's device (LP_NUM_THREADS, read when a device is
// created), so that the roof is for the cores the measured render had: a serve worker renders on
// its own LP_NUM_THREADS (server/render_stack.hpp, size_workers), not on every core.
inline swatchd::api::Expected<Roofline> measure_roofline(int threads, int size = 256) {
  using namespace swatchd::compute;
  const char* before = std::getenv("LP_NUM_THREADS");
  const std::string kept = before ? before : "";
  ::setenv("LP_NUM_THREADS", std::to_string(threads).c_str(), 1);
  auto device = Device::create("");
  if (before)
    ::setenv("LP_NUM_THREADS", kept.c_str(), 1);
  else
    ::unsetenv("LP_NUM_THREADS");
  if (!device) return device.error();
  constexpr std::uint32_t kInvocations = 1u << 16, kWorkgroup = 64;
  struct Push {
    std::int32_t iterations;
    float seed;
  };
  auto kernel = (*device)->kernel("fma_probe.comp", {}, {{kWorkgroup, 1}, sizeof(Push), {}});
  if (!kernel) return kernel.error();
  auto results = (*device)->create_buffer(kInvocations * 16);
  if (!results) return results.error();
  Roofline r;
  std::vector<double> rates;
  for (int iterations : {256, 2048, 2048, 2048, 2048, 2048}) {
    const Dispatch d{*kernel,
                     {{Binding::ProbeResults, results->get()}},
                     push_bytes(Push{iterations, 0.5f}),
                     groups_for(kInvocations, kWorkgroup),
                     1,
                     1};
    const auto t0 = std::chrono::steady_clock::now();
    if (auto st = (*device)->run({d}); !st) return st.error();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (iterations == 256) continue;  // warm-up
    rates.push_back(double(kInvocations) * iterations * 8 * 4 * 2 / s / 1e9);
  }
  std::sort(rates.begin(), rates.end());
  r.gflops = rates.back();  // the best run: the roof the device reaches when it gets the cores
  auto spirv = compile_compute_shader("swatch.comp", {{"MODEL_PHYSICAL", "1"}});
  if (!spirv) return spirv.error();
  r.flops_per_pixel = spirv_flops(*spirv);
  r.flops_per_swatch = r.flops_per_pixel * size * size;
  r.roofline_ms = r.flops_per_swatch / (r.gflops * 1e9) * 1e3;
  return r;
}

}  // namespace bench
