// Benchmark (not a test): end-to-end request latency and batch throughput of swatchd at
// 256 x 256, default quality, over HTTP on loopback against an in-process server.
//   build/tests/bench/bench_swatches [--runs N] [--size N]
// Prints a Markdown table of medians; docs/benchmarks.md quotes it with the machine it ran on.
#include <httplib.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "compute/renderer.hpp"
#include "server/http_server.hpp"
#include "server/swatch_service.hpp"

using namespace swatchd;

namespace {

std::string materials_gltf(int count) {
  nlohmann::json doc = {{"asset", {{"version", "2.0"}}}, {"materials", nlohmann::json::array()}};
  for (int i = 0; i < count; ++i) {
    const float t = count > 1 ? float(i) / float(count - 1) : 0.5f;
    doc["materials"].push_back({{"name", "m" + std::to_string(i)},
                                {"pbrMetallicRoughness",
                                 {{"baseColorFactor", {0.8, 0.3 + 0.5 * t, 0.2, 1.0}},
                                  {"metallicFactor", i % 2 ? 1.0 : 0.0},
                                  {"roughnessFactor", t}}},
                                {"extensions", {{"KHR_materials_ior", {{"ior", 1.2 + t}}}}}});
  }
  return doc.dump();
}

// Server-Timing "parse;dur=1.00, render;dur=2.00, ..." -> {parse: 1, render: 2, ...}
std::map<std::string, double> parse_server_timing(const std::string& h) {
  std::map<std::string, double> out;
  std::size_t pos = 0;
  while (pos < h.size()) {
    const auto end = h.find(',', pos);
    const std::string item =
        h.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
    const auto semi = item.find(";dur=");
    if (semi != std::string::npos) {
      std::string name = item.substr(0, semi);
      name.erase(0, name.find_first_not_of(' '));
      out[name] = std::atof(item.c_str() + semi + 5);
    }
    if (end == std::string::npos) break;
    pos = end + 1;
  }
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 9, size = 256;
  for (int i = 1; i + 1 < argc; ++i) {
    if (!std::strcmp(argv[i], "--runs"))
      runs = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--size"))
      size = std::atoi(argv[++i]);
  }
  auto renderer = compute::create_vulkan_renderer({});
  if (!renderer) {
    std::fprintf(stderr, "no renderer: %s\n", renderer.error().detail.c_str());
    return 1;
  }
  server::SwatchService service(**renderer, {});
  server::HttpConfig cfg;
  cfg.port = 0;
  server::HttpServer http(service, cfg);
  if (!http.bind_to_port("127.0.0.1", 0)) return 1;
  std::thread t([&] { http.listen_after_bind(); });
  http.wait_until_ready();
  httplib::Client client("127.0.0.1", http.port());
  client.set_read_timeout(600, 0);

  struct Case {
    const char* name;
    int materials;
    std::string iors;
  };
  const std::vector<Case> cases = {
      {"single swatch (1 material x 1 IOR)", 1, "1.5"},
      {"batch of 64 (8 materials x 8 IORs)", 8, "1.0,1.2,1.33,1.5,1.76,2.0,2.42,0"},
  };
  std::printf(
      "| request | swatches | end to end (ms) | render (ms) | tone map (ms) | PNG encode (ms) | "
      "parse (ms) | swatches/s |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const auto& c : cases) {
    const std::string body = materials_gltf(c.materials);
    const std::string path = "/v1/swatches?size=" + std::to_string(size) + "&ior=" + c.iors;
    std::vector<double> wall, render, tonemap, encode, parse;
    int swatches = 0;
    for (int r = 0; r < runs + 1; ++r) {  // the first run warms the pipeline cache
      const auto t0 = std::chrono::steady_clock::now();
      auto res = client.Post(path.c_str(), body, "model/gltf+json");
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      if (!res || res->status != 200) {
        std::fprintf(stderr, "request failed: %d %s\n", res ? res->status : -1,
                     res ? res->body.c_str() : "");
        return 1;
      }
      swatches = std::atoi(res->get_header_value("Swatch-Grid-Rows").c_str()) *
                 std::atoi(res->get_header_value("Swatch-Grid-Columns").c_str());
      if (r == 0) continue;
      auto st = parse_server_timing(res->get_header_value("Server-Timing"));
      wall.push_back(ms);
      render.push_back(st["render"]);
      tonemap.push_back(st["tonemap"]);
      encode.push_back(st["encode"]);
      parse.push_back(st["parse"]);
    }
    std::printf("| %s | %d | %.1f | %.1f | %.1f | %.1f | %.2f | %.1f |\n", c.name, swatches,
                median(wall), median(render), median(tonemap), median(encode), median(parse),
                swatches / (median(wall) / 1000.0));
  }
  std::printf("\nmedians of %d runs after one warm-up, %dx%d swatches, device: %s\n", runs, size,
              size, (*renderer)->device_info().device_name.c_str());
  http.stop();
  t.join();
  return 0;
}
