// Benchmark (not a test): the targets of docs/performance.md, for this build and a baseline
// binary side by side in the same run, each a `swatchd serve` child on loopback (so both pay
// the same machine load), 256 x 256, default quality (`preview`):
//   - exec to the first /readyz 200, and a first request needing 6 new shader variants: cold
//     (an empty SWATCHD_PIPELINE_CACHE_DIR, Mesa's shader cache off; the seed the build made
//     beside the binary, as a fresh install or container has it), cold without a seed
//     (SWATCHD_SEED_DIR=none: everything computed) and at a restart (the folder and Mesa's
//     shader cache as a previous start of the same build left them);
//   - a batch of 64 swatches (8 materials x 8 IORs) per request, ms per swatch end to end;
//   - one swatch per request, p50 and p99 over sequential requests;
//   - 1 and 8 concurrent clients sending one-swatch requests for --seconds each: throughput,
//     p99 and every status seen;
//   - the roofline: lavapipe's FMA rate (fma_probe.comp) against the split-sum kernel's FLOPs.
//   build/tests/bench/bench_swatches --server build/swatchd [--baseline OTHER/swatchd]
//                                    [--runs N] [--single N] [--starts N] [--seconds S]
// Prints Markdown tables of medians; tests/bench/performance_report.sh writes them into
// docs/performance.md.
#include <algorithm>
#include <atomic>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench_process.hpp"
#include "bench_roofline.hpp"
#include "server/render_stack.hpp"
#include "server/worker_pool.hpp"

using bench::ServerProcess;

namespace {

nlohmann::json material(int i, int count, const std::vector<std::string>& features = {}) {
  const float t = count > 1 ? float(i) / float(count - 1) : 0.5f;
  nlohmann::json m = {{"name", "m" + std::to_string(i)},
                      {"pbrMetallicRoughness",
                       {{"baseColorFactor", {0.8, 0.3 + 0.5 * t, 0.2, 1.0}},
                        {"metallicFactor", i % 2 ? 1.0 : 0.0},
                        {"roughnessFactor", t}}},
                      {"extensions", {{"KHR_materials_ior", {{"ior", 1.2 + t}}}}}};
  for (const std::string& f : features) {
    if (f == "clearcoat") m["extensions"]["KHR_materials_clearcoat"] = {{"clearcoatFactor", 1.0}};
    if (f == "sheen")
      m["extensions"]["KHR_materials_sheen"] = {{"sheenColorFactor", {0.5, 0.5, 0.5}}};
    if (f == "iridescence")
      m["extensions"]["KHR_materials_iridescence"] = {{"iridescenceFactor", 1.0}};
  }
  return m;
}

std::string gltf(const std::vector<nlohmann::json>& materials) {
  nlohmann::json doc = {{"asset", {{"version", "2.0"}}}, {"materials", materials}};
  return doc.dump();
}

std::string plain_materials(int count) {
  std::vector<nlohmann::json> ms;
  for (int i = 0; i < count; ++i) ms.push_back(material(i, count));
  return gltf(ms);
}

// Six materials, each its own shader variant (the feature sets of bench_variants).
std::string six_variant_materials() {
  const std::vector<std::vector<std::string>> sets = {{"clearcoat"},
                                                      {"sheen"},
                                                      {"iridescence"},
                                                      {"clearcoat", "sheen"},
                                                      {"sheen", "iridescence"},
                                                      {"clearcoat", "iridescence"}};
  std::vector<nlohmann::json> ms;
  for (std::size_t i = 0; i < sets.size(); ++i) ms.push_back(material(int(i), 6, sets[i]));
  return gltf(ms);
}

struct Sample {
  double wall = 0;
  std::map<std::string, double> timing;
  int swatches = 0;
};

bool post(ServerProcess& s, const std::string& path, const std::string& body, Sample& out) {
  const auto t0 = bench::Clock::now();
  auto res = s.client().Post(path.c_str(), body, "model/gltf+json");
  out.wall = bench::ms_since(t0);
  if (!res || res->status != 200) {
    std::fprintf(stderr, "request failed: %d %s\n", res ? res->status : -1,
                 res ? res->body.substr(0, 300).c_str() : "");
    return false;
  }
  out.timing = bench::parse_server_timing(res->get_header_value("Server-Timing"));
  out.swatches = std::atoi(res->get_header_value("Swatch-Grid-Rows").c_str()) *
                 std::atoi(res->get_header_value("Swatch-Grid-Columns").c_str());
  return true;
}

// Per build: the figures of the table.
struct Figures {
  std::vector<double> ready, batch_wall, single_wall, variants6, ready_warm, variants6_warm;
  std::vector<double> ready_unseeded;
  std::map<std::string, std::vector<double>> batch_stage, single_stage;
  double rps1 = 0, rps8 = 0, p99_1 = 0, p99_8 = 0;
  std::set<std::string> statuses8;
};

// `clients` threads, each with its own connection, posting `body` back to back for `seconds`.
struct Load {
  double rps = 0, p99 = 0;
  std::set<std::string> statuses;  // "200", "503 Retry-After: 1", ...
};
Load run_clients(int port, int clients, double seconds, const std::string& path,
                 const std::string& body) {
  std::mutex m;
  std::vector<double> latencies;
  Load out;
  std::atomic<int> done{0};
  const auto t0 = bench::Clock::now();
  std::vector<std::thread> threads;
  for (int c = 0; c < clients; ++c)
    threads.emplace_back([&] {
      httplib::Client client("127.0.0.1", port);
      client.set_read_timeout(60, 0);
      while (bench::ms_since(t0) < seconds * 1000) {
        const auto t = bench::Clock::now();
        auto res = client.Post(path.c_str(), body, "model/gltf+json");
        const double ms = bench::ms_since(t);
        std::string status = res ? std::to_string(res->status) : "no answer";
        if (res && res->status != 200)
          status += res->has_header("Retry-After") ? " Retry-After" : " no Retry-After";
        std::lock_guard<std::mutex> lock(m);
        out.statuses.insert(status);
        if (res && res->status == 200) {
          latencies.push_back(ms);
          done++;
        }
      }
    });
  for (auto& t : threads) t.join();
  out.rps = done.load() / (bench::ms_since(t0) / 1000);
  out.p99 = bench::percentile(latencies, 0.99);
  return out;
}

double per_swatch(double ms) {
  return ms / 64.0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> binaries;
  std::vector<std::string> names;
  int runs = 9, single = 200, starts = 3;
  double seconds = 10;
  for (int i = 1; i + 1 < argc; ++i) {
    if (!std::strcmp(argv[i], "--server")) {
      binaries.insert(binaries.begin(), argv[++i]);
      names.insert(names.begin(), "this build");
    } else if (!std::strcmp(argv[i], "--baseline")) {
      binaries.push_back(argv[++i]);
      names.push_back("baseline");
    } else if (!std::strcmp(argv[i], "--runs")) {
      runs = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--single")) {
      single = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--starts")) {
      starts = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--seconds")) {
      seconds = std::atof(argv[++i]);
    }
  }
  if (binaries.empty()) {
    std::fprintf(stderr, "usage: bench_swatches --server PATH [--baseline PATH] [--runs N]\n");
    return 2;
  }
  std::vector<Figures> fig(binaries.size());
  const std::vector<std::string> cached_env = {"MESA_SHADER_CACHE_DISABLE=true",
                                               "SWATCHD_PIPELINE_CACHE_DIR=none"};

  // Start-up and the 6-variant first request: fresh servers, alternating builds. Cold: a new
  // empty cache folder each start. Restart: one folder per build, filled by a first start (not
  // counted) that also renders the plain swatch; the baseline ignores the folder but not
  // Mesa's shader cache in it.
  const std::string six = six_variant_materials();
  const std::filesystem::path scratch =
      std::filesystem::temp_directory_path() / ("bench_swatches-" + std::to_string(::getpid()));
  const auto start = [&](std::size_t b, const std::vector<std::string>& env, double* ready,
                         double* variants) {
    ServerProcess s(binaries[b], env);
    if (!s.ready()) {
      std::fprintf(stderr, "%s did not become ready\n", binaries[b].c_str());
      return false;
    }
    if (ready) *ready = s.ready_ms();
    Sample x;
    if (!post(s, "/v1/swatches?ior=1.5", six, x)) return false;
    if (variants) *variants = x.wall;
    return variants || post(s, "/v1/swatches?ior=1.5", plain_materials(1), x);
  };
  const auto warm_env = [&](std::size_t b) {
    const std::string dir = (scratch / ("warm" + std::to_string(b))).string();
    std::filesystem::create_directories(dir + "/mesa");  // Mesa creates one level, not a path
    return std::vector<std::string>{"MESA_SHADER_CACHE_DISABLE=false",
                                    "MESA_SHADER_CACHE_DIR=" + dir + "/mesa",
                                    "SWATCHD_PIPELINE_CACHE_DIR=" + dir};
  };
  for (std::size_t b = 0; b < binaries.size(); ++b)
    if (!start(b, warm_env(b), nullptr, nullptr)) return 1;
  for (int r = 0; r < starts; ++r)
    for (std::size_t b = 0; b < binaries.size(); ++b) {
      const std::string cold_dir =
          (scratch / ("cold" + std::to_string(b) + "-" + std::to_string(r))).string();
      double ready = 0, variants = 0;
      if (!start(b, {"MESA_SHADER_CACHE_DISABLE=true", "SWATCHD_PIPELINE_CACHE_DIR=" + cold_dir},
                 &ready, &variants))
        return 1;
      fig[b].ready.push_back(ready);
      fig[b].variants6.push_back(variants);
      if (!start(b,
                 {"MESA_SHADER_CACHE_DISABLE=true", "SWATCHD_PIPELINE_CACHE_DIR=" + cold_dir + "n",
                  "SWATCHD_SEED_DIR=none"},
                 &ready, nullptr))
        return 1;
      fig[b].ready_unseeded.push_back(ready);
      if (!start(b, warm_env(b), &ready, &variants)) return 1;
      fig[b].ready_warm.push_back(ready);
      fig[b].variants6_warm.push_back(variants);
    }
  std::filesystem::remove_all(scratch);

  // Warm servers: the batch of 64 and the single swatch, requests alternating between builds.
  std::vector<std::unique_ptr<ServerProcess>> servers;
  for (const std::string& bin : binaries)
    servers.push_back(std::make_unique<ServerProcess>(bin, cached_env));
  const std::string batch_body = plain_materials(8), single_body = plain_materials(1);
  const std::string batch_path = "/v1/swatches?ior=1.0,1.2,1.33,1.5,1.76,2.0,2.42,0";
  const std::string single_path = "/v1/swatches?ior=1.5";
  for (auto& s : servers) {  // warm-up: pipelines, pools
    Sample x;
    if (!post(*s, batch_path, batch_body, x) || !post(*s, single_path, single_body, x)) return 1;
  }
  for (int r = 0; r < runs; ++r)
    for (std::size_t b = 0; b < servers.size(); ++b) {
      Sample x;
      if (!post(*servers[b], batch_path, batch_body, x)) return 1;
      fig[b].batch_wall.push_back(x.wall);
      for (const auto& [k, v] : x.timing) fig[b].batch_stage[k].push_back(v);
    }
  for (int r = 0; r < single; r += 10)
    for (std::size_t b = 0; b < servers.size(); ++b)
      for (int k = 0; k < 10; ++k) {
        Sample x;
        if (!post(*servers[b], single_path, single_body, x)) return 1;
        fig[b].single_wall.push_back(x.wall);
        for (const auto& [key, v] : x.timing) fig[b].single_stage[key].push_back(v);
      }
  // Concurrent clients: one, then eight, on each build in turn (the other one idle).
  for (std::size_t b = 0; b < servers.size(); ++b) {
    const Load one = run_clients(servers[b]->port(), 1, seconds, single_path, single_body);
    const Load eight = run_clients(servers[b]->port(), 8, seconds, single_path, single_body);
    fig[b].rps1 = one.rps;
    fig[b].p99_1 = one.p99;
    fig[b].rps8 = eight.rps;
    fig[b].p99_8 = eight.p99;
    fig[b].statuses8 = eight.statuses;
    fig[b].statuses8.insert(one.statuses.begin(), one.statuses.end());
  }
  servers.clear();

  std::printf("| figure | target |");
  for (const auto& n : names) std::printf(" %s |", n.c_str());
  if (names.size() == 2) std::printf(" baseline / this build |");
  std::printf("\n|---|---|");
  for (std::size_t i = 0; i < names.size(); ++i) std::printf("---|");
  if (names.size() == 2) std::printf("---|");
  std::printf("\n");
  auto row = [&](const char* what, const char* target, auto value) {
    std::printf("| %s | %s |", what, target);
    std::vector<double> v;
    for (const Figures& f : fig) {
      v.push_back(value(f));
      std::printf(" %.1f |", v.back());
    }
    if (v.size() == 2) std::printf(" %.2fx |", v[0] > 0 ? v[1] / v[0] : 0.0);
    std::printf("\n");
  };
  row("exec to /readyz 200, cold (ms)", "<= 1000",
      [](const Figures& f) { return bench::median(f.ready); });
  row("exec to /readyz 200, cold without a seed (ms)", "",
      [](const Figures& f) { return bench::median(f.ready_unseeded); });
  row("exec to /readyz 200, restart (ms)", "<= 1000",
      [](const Figures& f) { return bench::median(f.ready_warm); });
  row("first request needing 6 new variants, cold (ms)", "<= 1000",
      [](const Figures& f) { return bench::median(f.variants6); });
  row("first request needing 6 new variants, restart (ms)", "<= 1000",
      [](const Figures& f) { return bench::median(f.variants6_warm); });
  row("batch of 64: end to end per swatch (ms)", "<= 4.8",
      [](const Figures& f) { return per_swatch(bench::median(f.batch_wall)); });
  for (const char* stage : {"parse", "render", "tonemap", "encode"}) {
    const std::string label = std::string("&nbsp;&nbsp;batch of 64: ") + stage + " per swatch (ms)";
    row(label.c_str(), "", [&](const Figures& f) {
      auto it = f.batch_stage.find(stage);
      return it == f.batch_stage.end() ? 0.0 : per_swatch(bench::median(it->second));
    });
  }
  row("one swatch per request: p50 (ms)", "<= 8",
      [](const Figures& f) { return bench::percentile(f.single_wall, 0.5); });
  row("one swatch per request: p99 (ms)", "<= 20",
      [](const Figures& f) { return bench::percentile(f.single_wall, 0.99); });
  for (const char* stage : {"parse", "render", "tonemap", "encode"}) {
    const std::string label = std::string("&nbsp;&nbsp;one swatch: ") + stage + " (ms, p50)";
    row(label.c_str(), "", [&](const Figures& f) {
      auto it = f.single_stage.find(stage);
      return it == f.single_stage.end() ? 0.0 : bench::median(it->second);
    });
  }
  row("1 client: one-swatch requests per second", "", [](const Figures& f) { return f.rps1; });
  row("8 clients: one-swatch requests per second", "", [](const Figures& f) { return f.rps8; });
  row("8 clients / 1 client, throughput (x)", ">= 2.5",
      [](const Figures& f) { return f.rps1 > 0 ? f.rps8 / f.rps1 : 0.0; });
  row("8 clients: p99 (ms)", "<= 50", [](const Figures& f) { return f.p99_8; });
  for (std::size_t b = 0; b < fig.size(); ++b) {
    std::string seen;
    for (const std::string& st : fig[b].statuses8) seen += (seen.empty() ? "" : ", ") + st;
    std::printf("\nstatuses seen by the clients (%s): %s\n", names[b].c_str(), seen.c_str());
  }
  std::printf(
      "\nmedians; %d start(s) per build, %d batch requests, %d single requests per build, "
      "alternating between builds; clients %.0f s each, one build at a time; 256 x 256, "
      "quality preview; warm servers run with MESA_SHADER_CACHE_DISABLE=true\n\n",
      starts, runs, (single + 9) / 10 * 10, seconds);

  // The roofline, in this process once the servers are gone, on as many lavapipe threads as
  // each of serve's workers has (the renders measured above ran on one worker each).
  const int threads =
      swatchd::server::size_workers(swatchd::server::default_worker_count(), 0).threads_per_worker;
  const auto roof = bench::measure_roofline(threads);
  if (!roof) {
    std::fprintf(stderr, "roofline: %s\n", roof.error().detail.c_str());
    return 1;
  }
  const double single_render = bench::median(fig[0].single_stage["render"]);
  std::printf("| roofline (this build) | value |\n|---|---|\n");
  std::printf(
      "| lavapipe FMA rate, fma_probe.comp on %d thread(s), a worker's (GFLOP/s) | %.1f |\n",
      threads, roof->gflops);
  std::printf(
      "| split-sum kernel, plain variant: FLOPs per shaded pixel (static SPIR-V count) | %.0f |\n",
      roof->flops_per_pixel);
  std::printf("| FLOPs per 256 x 256 swatch | %.2fe6 |\n", roof->flops_per_swatch / 1e6);
  std::printf("| roofline time per swatch (ms) | %.2f |\n", roof->roofline_ms);
  std::printf("| measured render of one swatch, p50 (ms) | %.2f |\n", single_render);
  std::printf("| measured / roofline | %.1fx |\n", single_render / roof->roofline_ms);
  // The kernel's throughput: the batch of 64's render per swatch, where the fixed cost of a
  // request (upload, submit, wait, read back) is shared by 64.
  const double batch_render = per_swatch(bench::median(fig[0].batch_stage["render"]));
  std::printf("| measured render per swatch in the batch of 64 (ms) | %.2f |\n", batch_render);
  std::printf("| batch of 64 / roofline | %.1fx |\n", batch_render / roof->roofline_ms);
  return 0;
}
