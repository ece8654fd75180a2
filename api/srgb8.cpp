#include "api/srgb8.hpp"

#include <algorithm>
#include <cmath>

#include "api/srgb.hpp"

namespace swatchd::api {
namespace {

// thresholds[k] = the linear value of the sRGB code k + 0.5: values below it round to k or less.
const std::array<float, 255>& srgb8_thresholds() {
  static const std::array<float, 255> t = [] {
    std::array<float, 255> out{};
    for (int k = 0; k < 255; ++k) out[std::size_t(k)] = float(srgb_decode((k + 0.5) / 255.0));
    return out;
  }();
  return t;
}

}  // namespace

const std::array<float, 256>& srgb8_to_linear_table() {
  static const std::array<float, 256> t = [] {
    std::array<float, 256> out{};
    for (int i = 0; i < 256; ++i) out[std::size_t(i)] = float(srgb_decode(i / 255.0));
    return out;
  }();
  return t;
}

std::uint8_t linear_to_srgb8(float linear) {
  if (!(linear > 0.0f)) return 0;
  if (linear >= 1.0f) return 255;
  // A coarse table gives the code at the bucket's lower end; the exact thresholds finish it
  // (at most a step or two: the steepest part, the linear segment, is 0.8 codes per bucket).
  static const std::array<std::uint8_t, 4097> coarse = [] {
    std::array<std::uint8_t, 4097> out{};
    const auto& t = srgb8_thresholds();
    for (int i = 0; i <= 4096; ++i)
      out[std::size_t(i)] =
          std::uint8_t(std::upper_bound(t.begin(), t.end(), float(i) / 4096.0f) - t.begin());
    return out;
  }();
  const auto& t = srgb8_thresholds();
  int code = coarse[std::size_t(linear * 4096.0f)];
  while (code < 255 && linear >= t[std::size_t(code)]) ++code;
  return std::uint8_t(code);
}

std::uint8_t linear_to_unorm8(float v) {
  if (!(v > 0.0f)) return 0;
  if (v >= 1.0f) return 255;
  return std::uint8_t(std::lround(v * 255.0f));
}

}  // namespace swatchd::api
