// Benchmark (not a test): PNG encode time and size for zlib levels and row filters, on real
// swatches (a 256 x 256 swatch and the 2048 x 2048 sheet of bench_swatches' 64-swatch batch).
//   build/tests/bench/bench_png [--runs N]
// Prints a Markdown table of medians; docs/performance.md quotes it.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include "compute/renderer.hpp"
#include "server/image_io.hpp"

using namespace swatchd;

namespace {

// bench_swatches' materials: 8 of them, dielectric and metal, roughness 0..1.
std::vector<compute::SwatchJob> jobs(int materials, const std::vector<double>& iors) {
  std::vector<compute::SwatchJob> out;
  for (int i = 0; i < materials; ++i) {
    const float t = materials > 1 ? float(i) / float(materials - 1) : 0.5f;
    for (double ior : iors) {
      compute::SwatchJob j;
      j.material.base_color = {0.8f, 0.3f + 0.5f * t, 0.2f, 1.0f};
      j.material.metallic = i % 2 ? 1.0f : 0.0f;
      j.material.roughness = t;
      j.ior = ior;
      out.push_back(j);
    }
  }
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

struct Image {
  const char* name;
  int width, height;
  std::vector<std::uint8_t> rgba;
};

}  // namespace

int main(int argc, char** argv) {
  int runs = 5;
  for (int i = 1; i + 1 < argc; ++i)
    if (!std::strcmp(argv[i], "--runs")) runs = std::atoi(argv[++i]);
  auto renderer = compute::create_vulkan_renderer({});
  if (!renderer) {
    std::fprintf(stderr, "no renderer: %s\n", renderer.error().detail.c_str());
    return 1;
  }
  compute::RenderBatch batch;
  batch.jobs = jobs(8, {1.0, 1.2, 1.33, 1.5, 1.76, 2.0, 2.42, 0});
  batch.settings.want_linear = false;
  auto result = (*renderer)->render(batch);
  if (!result) {
    std::fprintf(stderr, "render failed: %s\n", result.error().detail.c_str());
    return 1;
  }
  const int size = batch.settings.size;
  std::vector<Image> images;
  images.push_back({"swatch 256x256", size, size, result->display[3].rgba});
  Image sheet{"sheet 2048x2048 (64 swatches)", size * 8, size * 8, {}};
  sheet.rgba.resize(std::size_t(sheet.width) * sheet.height * 4);
  for (std::size_t i = 0; i < result->display.size(); ++i) {
    const std::size_t row = i / 8, col = i % 8;
    for (int y = 0; y < size; ++y)
      std::memcpy(&sheet.rgba[((row * size + y) * sheet.width + col * size) * 4],
                  &result->display[i].rgba[std::size_t(y) * size * 4], std::size_t(size) * 4);
  }
  images.push_back(std::move(sheet));

  // Today's encoder before libdeflate (OIIO -> libpng -> zlib), as the reference rows.
  struct Oiio {
    const char* name;
    int level, filter_bits;  // png:filter 0 = libpng's adaptive choice
  };
  const Oiio oiio[] = {{"adaptive", 3, 0}, {"adaptive", 1, 0}, {"sub", 1, 16}, {"none", 1, 8}};
  struct Filter {
    const char* name;
    server::PngFilter filter;
  };
  const Filter filters[] = {{"none", server::PngFilter::None},
                            {"sub", server::PngFilter::Sub},
                            {"up", server::PngFilter::Up},
                            {"paeth", server::PngFilter::Paeth}};
  const int levels[] = {1, 2, 3, 4, 6};
  std::printf(
      "| image | encoder | level | filter | encode (ms) | bytes |\n|---|---|---|---|---|---|\n");
  auto measure = [&](const auto& encode) {
    std::vector<double> ms;
    std::size_t bytes = 0;
    for (int r = 0; r < runs; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      bytes = encode();
      ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    return std::pair{median(ms), bytes};
  };
  for (const Image& img : images) {
    for (const Oiio& o : oiio) {
      const auto [ms, bytes] = measure([&] {
        OIIO::ImageSpec spec(img.width, img.height, 4, OIIO::TypeDesc::UINT8);
        spec.attribute("oiio:UnassociatedAlpha", 1);
        spec.attribute("png:compressionLevel", o.level);
        if (o.filter_bits) spec.attribute("png:filter", o.filter_bits);
        std::vector<unsigned char> out;
        OIIO::Filesystem::IOVecOutput proxy(out);
        auto w = OIIO::ImageOutput::create("x.png", &proxy);
        if (!w || !w->open("x.png", spec) ||
            !w->write_image(OIIO::TypeDesc::UINT8, img.rgba.data()) || !w->close())
          return std::size_t(0);
        return out.size();
      });
      std::printf("| %s | OIIO + zlib | %d | %s | %.2f | %zu |\n", img.name, o.level, o.name, ms,
                  bytes);
    }
    for (int level : levels)
      for (const Filter& f : filters) {
        const auto [ms, bytes] = measure([&] {
          auto png = server::encode_png(img.rgba.data(), img.width, img.height, {level, f.filter});
          return png ? png->size() : 0;
        });
        std::printf("| %s | libdeflate | %d | %s | %.2f | %zu |\n", img.name, level, f.name, ms,
                    bytes);
      }
  }
  std::printf("\nmedians of %d encodes\n", runs);
  return 0;
}
