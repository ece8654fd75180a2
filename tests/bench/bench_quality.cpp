// Benchmark (not a test): the quality ladder as measured points. For each preset, the time per
// swatch (256 x 256, in a batch of the whole panel and alone) and the error of every panel
// material against the `reference` preset of the same material model, environment and size.
//   build/tests/bench/bench_quality [--shared DIR] [--error-size N] [--runs N] [--out DIR]
//       [--cache DIR] [--quick] [--no-timing] [--no-reference-timing] [--hdr-only]
//       [--env NAME]... [--panel opaque|glass] [--rings]
// --env NAME (repeatable) measures under these environments instead: `studio`, `sun` (a small,
// very bright sun over a dim sky, the tests' sun_map) or a file name under DIR/assets/env/ (e.g.
// venice_sunset_1k.hdr) or a path to an HDR file; the first is the one timed.
// --panel glass measures the glass panel (glass_panel) instead of the opaque one; it writes
// DIR/quality-glass.csv and the generated part of DIR/quality-glass.md.
// Writes DIR/quality.csv and the generated part of DIR/quality.md (between its markers, the rest
// kept: write_generated); tests/bench/plot_quality.py draws DIR/quality.png.
// --cache DIR keeps each reference image (keyed by environment, model, size, material and the
// reference preset's parameters) so that a rerun after changing a faster rung does not pay for
// the reference again; clear it after changing the reference's own kernel path.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "api/quality.hpp"
#include "compute/renderer.hpp"
#include "server/image_io.hpp"
#include "tests/support/sun_map.hpp"

using namespace swatchd;

namespace {

struct PanelMaterial {
  std::string name;
  api::Material material;
  double ior;
};

api::Material make(std::array<float, 3> base, float metallic, float roughness) {
  api::Material m;
  m.base_color = {base[0], base[1], base[2], 1};
  m.metallic = metallic;
  m.roughness = roughness;
  return m;
}

// The panel of the issue: roughness 0, 0.05, 0.3, 1; metallic 0 and 1; ior 1, 1.33, 1.5, 2.42,
// 0 (the Fresnel-one mode) and 10; specular 0.5 with a coloured specularColor.
std::vector<PanelMaterial> panel() {
  std::vector<PanelMaterial> p;
  for (float r : {0.0f, 0.05f, 0.3f, 1.0f}) {
    char n[64];
    std::snprintf(n, sizeof n, "grey dielectric r%.2g", r);
    p.push_back({n, make({0.8f, 0.8f, 0.8f}, 0, r), 1.5});
    std::snprintf(n, sizeof n, "gold metal r%.2g", r);
    p.push_back({n, make({1.0f, 0.77f, 0.34f}, 1, r), 1.5});
  }
  for (double ior : {1.0, 1.33, 2.42, 0.0, 10.0}) {
    char n[64];
    std::snprintf(n, sizeof n, "black dielectric r0.05 ior %g", ior);
    p.push_back({n, make({0.02f, 0.02f, 0.02f}, 0, 0.05f), ior});
  }
  api::Material spec = make({0.5f, 0.5f, 0.5f}, 0, 0.3f);
  spec.specular = 0.5f;
  spec.specular_color = {1.0f, 0.5f, 0.2f};
  p.push_back({"specular 0.5 coloured r0.3", spec, 1.5});
  return p;
}

// --panel glass: the glass panel of the issue: smooth and rough, solid and thin-walled, with
// and without dispersion (and one absorbing volume), through the same rungs.
std::vector<PanelMaterial> glass_panel() {
  auto glass = [](float roughness, bool solid) {
    api::Material m = make({1, 1, 1}, 0, roughness);
    m.transmission = 1;
    m.thickness = solid ? 1.0f : 0.0f;
    return m;
  };
  std::vector<PanelMaterial> p;
  p.push_back({"glass solid r0 ior 1.5", glass(0, true), 1.5});
  p.push_back({"glass solid r0 ior 2.42", glass(0, true), 2.42});
  p.push_back({"glass solid r0.3 ior 1.5", glass(0.3f, true), 1.5});
  api::Material tinted = glass(0.1f, true);
  tinted.attenuation_color = {0.9f, 0.4f, 0.2f};
  tinted.attenuation_distance = 1.0;
  p.push_back({"glass absorbing r0.1", tinted, 1.5});
  api::Material flint = glass(0, true);
  flint.dispersion = 3.0f;  // Abbe number about 6.7: strongly dispersive
  p.push_back({"glass dispersive r0 ior 1.6", flint, 1.6});
  api::Material rough_flint = glass(0.3f, true);
  rough_flint.dispersion = 3.0f;
  p.push_back({"glass dispersive r0.3 ior 1.6", rough_flint, 1.6});
  p.push_back({"glass thin-walled r0", glass(0, false), 1.5});
  p.push_back({"glass thin-walled r0.2", glass(0.2f, false), 1.5});
  return p;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

struct Errors {
  double rmse_linear = 0, max_linear = 0, rmse8 = 0, psnr8 = 0, share_off = 0;
};

// Over the pixels the sphere covers in either image (background composited to black).
Errors compare(const compute::LinearImage& a, const compute::DisplayImage& a8,
               const compute::LinearImage& ref, const compute::DisplayImage& ref8) {
  Errors e;
  double sum = 0, sum8 = 0;
  std::size_t n = 0, off = 0;
  for (std::size_t i = 0; i < a.rgba.size() / 4; ++i) {
    if (a.rgba[i * 4 + 3] <= 0 && ref.rgba[i * 4 + 3] <= 0) continue;
    ++n;
    bool pixel_off = false;
    for (int c = 0; c < 3; ++c) {
      const double d = double(a.rgba[i * 4 + c]) - ref.rgba[i * 4 + c];
      sum += d * d;
      e.max_linear = std::max(e.max_linear, std::abs(d));
      const double d8 = double(a8.rgba[i * 4 + c]) - ref8.rgba[i * 4 + c];
      sum8 += d8 * d8;
      pixel_off = pixel_off || std::abs(d8) > 1;
    }
    off += pixel_off;
  }
  e.rmse_linear = std::sqrt(sum / (3.0 * n));
  e.rmse8 = std::sqrt(sum8 / (3.0 * n));
  e.psnr8 = e.rmse8 > 0 ? 20 * std::log10(255.0 / e.rmse8) : 99;
  e.share_off = double(off) / n;
  return e;
}

// --rings: where on the sphere an error lies. 8-bit RMSE and mean signed error (this minus the
// reference) per ring of the image radius (0 the centre, 1 the silhouette), the radius
// measured from the image centre in units of the farthest covered pixel.
std::string ring_report(const compute::DisplayImage& a8, const compute::DisplayImage& ref8,
                        const compute::LinearImage& ref, int size) {
  const double edges[] = {0.0, 0.5, 0.7, 0.8, 0.9, 0.95, 1.0001};
  const int rings = int(std::size(edges)) - 1;
  std::vector<double> sum2(rings), sum(rings), n(rings);
  auto radius = [&](std::size_t i) {
    const double x = double(i % size) + 0.5 - size / 2.0, y = double(i / size) + 0.5 - size / 2.0;
    return std::sqrt(x * x + y * y);
  };
  double r_max = 0;
  for (std::size_t i = 0; i < ref.rgba.size() / 4; ++i)
    if (ref.rgba[i * 4 + 3] > 0) r_max = std::max(r_max, radius(i));
  for (std::size_t i = 0; i < ref.rgba.size() / 4 && r_max > 0; ++i) {
    if (ref.rgba[i * 4 + 3] <= 0) continue;
    const double r = radius(i) / r_max;
    int k = 0;
    while (k + 1 < rings && r >= edges[k + 1]) ++k;
    for (int c = 0; c < 3; ++c) {
      const double d8 = double(a8.rgba[i * 4 + c]) - ref8.rgba[i * 4 + c];
      sum2[k] += d8 * d8;
      sum[k] += d8;
      n[k] += 1;
    }
  }
  std::string out;
  char cell[64];
  for (int k = 0; k < rings; ++k) {
    std::snprintf(cell, sizeof cell, " %.2f:%.2f(%+.2f)", edges[k],
                  n[k] > 0 ? std::sqrt(sum2[k] / n[k]) : 0.0, n[k] > 0 ? sum[k] / n[k] : 0.0);
    out += cell;
  }
  return out;
}

std::shared_ptr<compute::EnvironmentImage> load_hdr(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  api::Limits limits;
  auto img = server::decode_environment(ss.str(), limits, "bench:" + path);
  if (!img) {
    std::fprintf(stderr, "cannot load %s: %s\n", path.c_str(), img.error().detail.c_str());
    return nullptr;
  }
  return *img;
}

// A cached reference image: width, height, the batch's samples per pixel and standard errors,
// linear floats, display bytes.
bool read_cached(const std::string& path, compute::LinearImage& lin, compute::DisplayImage& disp,
                 compute::RenderResult& r) {
  std::ifstream in(path, std::ios::binary);
  int wh[3];
  double se[2];
  if (!in.read(reinterpret_cast<char*>(wh), sizeof wh) || wh[0] <= 0 || wh[1] <= 0) return false;
  if (!in.read(reinterpret_cast<char*>(se), sizeof se)) return false;
  r.samples = wh[2];
  r.std_error_rms = se[0];
  r.std_error_max = se[1];
  lin.width = disp.width = wh[0];
  lin.height = disp.height = wh[1];
  lin.rgba.resize(std::size_t(wh[0]) * wh[1] * 4);
  disp.rgba.resize(lin.rgba.size());
  in.read(reinterpret_cast<char*>(lin.rgba.data()), std::streamsize(lin.rgba.size() * 4));
  in.read(reinterpret_cast<char*>(disp.rgba.data()), std::streamsize(disp.rgba.size()));
  return bool(in);
}

void write_cached(const std::string& path, const compute::LinearImage& lin,
                  const compute::DisplayImage& disp, const compute::RenderResult& r) {
  std::ofstream out(path, std::ios::binary);
  const int wh[3] = {lin.width, lin.height, r.samples};
  const double se[2] = {r.std_error_rms, r.std_error_max};
  out.write(reinterpret_cast<const char*>(wh), sizeof wh);
  out.write(reinterpret_cast<const char*>(se), sizeof se);
  out.write(reinterpret_cast<const char*>(lin.rgba.data()), std::streamsize(lin.rgba.size() * 4));
  out.write(reinterpret_cast<const char*>(disp.rgba.data()), std::streamsize(disp.rgba.size()));
}

// What a preset's integrator is, in the generated table's words.
std::string integrator_label(const api::Quality& q) {
  if (q.integrator == api::Integrator::SplitSum) return "split sum";
  if (q.quadrature_tolerance <= 0) return "Monte Carlo (RQMC, MIS)";
  char b[96];
  std::snprintf(b, sizeof b, "texel quadrature (tolerance %g, up to %d rays)",
                q.quadrature_tolerance, q.quadrature_rays);
  std::string label = b;
  if (q.quadrature_min_roughness > 0) {
    std::snprintf(b, sizeof b, " at roughness >= %.2f", q.quadrature_min_roughness);
    label += b;
  }
  return label + ", Monte Carlo (RQMC, MIS) for the rest";
}

// The reference preset's parameters, for the cache key: without the filtered-sampling and
// quadrature fields, which the reference does not use (0), so that references cached before
// they existed stay valid, nor the specular prefilter's samples (Monte Carlo reads level 0 and
// the irradiance only).
std::string reference_key(const api::Quality& q) {
  nlohmann::json j = api::quality_json(q);
  j.erase("filtered_samples");
  j.erase("filtered_rays");
  j.erase("quadrature_tolerance");
  j.erase("quadrature_rays");
  j.erase("quadrature_min_roughness");
  j.erase("prefilter_samples");
  return j.dump();
}

// The measured part of DIR/quality.md lies between these markers; what is outside them (the
// hand-written sections) is kept. A file without them gets a title and the markers.
constexpr const char* kBegin = "<!-- generated by tests/bench/bench_quality --out: begin -->";
constexpr const char* kEnd = "<!-- generated by tests/bench/bench_quality --out: end -->";

void write_generated(const std::string& path, const std::string& title, const std::string& body) {
  std::string text;
  {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  const auto b = text.find(kBegin), e = text.find(kEnd);
  const std::string block = std::string(kBegin) + "\n\n" + body + "\n" + kEnd;
  if (b != std::string::npos && e != std::string::npos && b < e)
    text = text.substr(0, b) + block + text.substr(e + std::strlen(kEnd));
  else
    text = "# " + title + "\n\n" + block + "\n";
  std::ofstream(path) << text;
}

}  // namespace

// The worst 8-bit RMSE over the panel of one rung under one environment and model.
struct Worst {
  std::string where;  // "environment/model"
  bool map;           // under a map (an HDRI or the sun map), not the built-in studio
  double rmse8;
};

// Issue 10's targets per rung, and the time half of the Pareto front (each rung strictly
// faster than the next more accurate one; the accuracy half is the ladder condition above).
struct RungTarget {
  const char* preset;
  double max_ms;        // per swatch, batch (0: no time target)
  double studio, maps;  // worst 8-bit RMSE under studio and under a map
};
constexpr RungTarget kRungTargets[] = {
    {"preview", 0, 4.0, 8.0}, {"balanced", 50, 2.0, 2.0}, {"final", 400, 1.0, 1.0}};

template <class Timing>
std::string targets_report(const std::vector<api::Quality>& presets,
                           const std::map<std::string, Timing>& timing,
                           const std::map<std::string, std::vector<Worst>>& worst8) {
  std::ostringstream md;
  md << "## Targets (issue 10)\n\n| rung | time target | ms/swatch (batch) | error target | "
        "worst over the panel | holds |\n|---|---|---|---|---|---|\n";
  for (const auto& t : kRungTargets) {
    const auto w = worst8.find(t.preset);
    if (w == worst8.end()) continue;
    const auto ms = timing.find(t.preset);
    const double batch_ms = ms == timing.end() ? 0 : ms->second.batch_ms;
    bool ok = t.max_ms <= 0 || (batch_ms > 0 && batch_ms <= t.max_ms);
    std::string cells;
    for (const auto& x : w->second) {
      const double limit = x.map ? t.maps : t.studio;
      ok = ok && x.rmse8 <= limit;
      char b[160];
      std::snprintf(b, sizeof b, "%s%s %.2f%s", cells.empty() ? "" : "; ", x.where.c_str(), x.rmse8,
                    x.rmse8 <= limit ? "" : " (over)");
      cells += b;
    }
    char time_target[32] = "-", time[32] = "not timed";
    if (t.max_ms > 0) std::snprintf(time_target, sizeof time_target, "<= %.0f ms", t.max_ms);
    if (batch_ms > 0) std::snprintf(time, sizeof time, "%.1f", batch_ms);
    char row[160];
    std::snprintf(row, sizeof row, "| %s | %s | %s | <= %.0f/255 studio, <= %.0f/255 maps | ",
                  t.preset, time_target, time, t.studio, t.maps);
    md << row << cells << " | " << (ok ? "**yes**" : "**no**") << " |\n";
  }
  md << "\n- each rung strictly faster than the next more accurate one: ";
  std::string slower;
  for (std::size_t p = 0; p + 2 < presets.size(); ++p) {
    const auto a = timing.find(presets[p].preset), b = timing.find(presets[p + 1].preset);
    if (a == timing.end() || b == timing.end() || a->second.batch_ms <= 0) continue;
    if (a->second.batch_ms >= b->second.batch_ms)
      slower += " " + presets[p].preset + " (" + std::to_string(a->second.batch_ms) +
                " ms) is not faster than " + presets[p + 1].preset + ";";
  }
  md << (slower.empty() ? "**holds**" : "**does not hold**:" + slower) << "\n";
  return md.str();
}

int main(int argc, char** argv) {
  std::string shared = "../shared", out = "docs", cache, only, panel_name = "opaque";
  std::vector<std::string> sets, env_names;
  int error_size = 96, runs = 3, time_size = 256;
  for (int i = 1; i + 1 < argc; ++i) {
    if (!std::strcmp(argv[i], "--shared"))
      shared = argv[++i];
    else if (!std::strcmp(argv[i], "--error-size"))
      error_size = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--runs"))
      runs = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--out"))
      out = argv[++i];
    else if (!std::strcmp(argv[i], "--cache"))
      cache = argv[++i];
    else if (!std::strcmp(argv[i], "--presets"))
      only = argv[++i];
    else if (!std::strcmp(argv[i], "--set"))
      sets.push_back(argv[++i]);
    else if (!std::strcmp(argv[i], "--panel"))
      panel_name = argv[++i];
    else if (!std::strcmp(argv[i], "--env"))
      env_names.push_back(argv[++i]);
  }
  if (!cache.empty()) std::filesystem::create_directories(cache);
  std::filesystem::create_directories(out);
  // --quick: studio and model=physical only (for trying a change; the published run has both).
  bool quick = false;
  for (int i = 1; i < argc; ++i) quick = quick || !std::strcmp(argv[i], "--quick");
  auto renderer = compute::create_vulkan_renderer({});
  if (!renderer) {
    std::fprintf(stderr, "no renderer: %s\n", renderer.error().detail.c_str());
    return 1;
  }
  if (panel_name != "opaque" && panel_name != "glass") {
    std::fprintf(stderr, "--panel: opaque or glass\n");
    return 2;
  }
  const auto materials = panel_name == "glass" ? glass_panel() : panel();
  std::vector<compute::SwatchJob> jobs;
  for (const auto& m : materials) jobs.push_back({m.material, m.ior});

  struct Env {
    std::string name;
    std::shared_ptr<compute::EnvironmentImage> image;
  };
  std::vector<Env> envs = {{"studio", nullptr}};
  const std::string hdr = shared + "/assets/env/empty_warehouse_01_1k.hdr";
  // --hdr-only: the HDRI without studio, model=physical (with --quick: for trying a change).
  bool hdr_only = false;
  for (int i = 1; i < argc; ++i) hdr_only = hdr_only || !std::strcmp(argv[i], "--hdr-only");
  if (hdr_only) envs.clear();
  if (quick && !hdr_only) {
  } else if (std::filesystem::exists(hdr))
    envs.push_back({"empty_warehouse_01_1k.hdr", load_hdr(hdr)});
  else
    std::fprintf(stderr, "note: %s absent, measuring under studio only\n", hdr.c_str());
  if (!env_names.empty()) envs.clear();
  for (const auto& name : env_names) {
    if (name == "studio") {
      envs.push_back({"studio", nullptr});
    } else if (name == "sun") {
      envs.push_back({"sun", test::sun_map()});
    } else {
      const std::string path =
          std::filesystem::exists(name) ? name : shared + "/assets/env/" + name;
      auto image = load_hdr(path);
      if (!image) return 1;
      envs.push_back({std::filesystem::path(path).filename().string(), image});
    }
  }

  // --presets a,b: only these rungs (the reference is always measured); --set preset.samples=N
  // or preset.target_error=E, .light_samples, .specular_levels, .prefilter_samples, .env_width:
  // try a rung's parameter.
  std::vector<api::Quality> presets;
  // A deprecated alias (draft = preview) is no rung of its own: measured only when named.
  for (const auto& q : api::quality_presets())
    if (q.preset == "reference" || (only.empty() && !api::quality_json(q).contains("deprecated")) ||
        ("," + only + ",").find("," + q.preset + ",") != std::string::npos)
      presets.push_back(q);
  for (const auto& kv : sets) {
    const auto dot = kv.find('.'), eq = kv.find('=');
    for (auto& q : presets) {
      if (dot == std::string::npos || eq == std::string::npos || kv.substr(0, dot) != q.preset)
        continue;
      const std::string key = kv.substr(dot + 1, eq - dot - 1);
      const double v = std::atof(kv.c_str() + eq + 1);
      if (key == "samples") q.samples = int(v);
      if (key == "target_error") q.target_error = v;
      if (key == "light_samples") q.light_samples = int(v);
      if (key == "filtered_samples") q.filtered_samples = int(v);
      if (key == "filtered_rays") q.filtered_rays = int(v);
      if (key == "quadrature_tolerance") q.quadrature_tolerance = v;
      if (key == "quadrature_rays") q.quadrature_rays = int(v);
      if (key == "quadrature_min_roughness") q.quadrature_min_roughness = v;
      if (key == "specular_levels") q.specular_levels = int(v);
      if (key == "prefilter_samples") q.prefilter_samples = int(v);
      if (key == "env_width") q.env_width = int(v);
      if (key == "transmission_samples") q.transmission_samples = int(v);
      if (key == "bounces") q.bounces = int(v);
      if (key == "irradiance_width") q.irradiance_width = int(v);
    }
  }
  bool rings = false;
  for (int i = 1; i < argc; ++i) rings = rings || !std::strcmp(argv[i], "--rings");
  bool measure_time = true, time_reference = true;
  for (int i = 1; i < argc; ++i) measure_time = measure_time && std::strcmp(argv[i], "--no-timing");
  // --no-reference-timing: time the rungs only (the reference's 256 x 256 render takes minutes).
  for (int i = 1; i < argc; ++i)
    time_reference = time_reference && std::strcmp(argv[i], "--no-reference-timing");
  if (envs.empty()) return 1;
  auto settings_for = [&](const api::Quality& q, api::Model model, const Env& env, int size) {
    compute::RenderSettings s;
    s.size = size;
    s.model = model;
    s.quality = q;
    s.environment = env.image ? env.image->key : env.name;
    s.custom_environment = env.image;
    s.background.kind = api::Background::Kind::Color;  // black matte: error over the sphere only
    s.background.srgb = {0, 0, 0};
    return s;
  };
  auto render = [&](const std::vector<compute::SwatchJob>& j, const compute::RenderSettings& s) {
    auto r = (*renderer)->render({j, s});
    if (!r) {
      std::fprintf(stderr, "render failed: %s\n", r.error().detail.c_str());
      std::exit(1);
    }
    return std::move(*r);
  };

  // ---- time per swatch, 256 x 256, under studio, model=physical (the model does not change cost)
  struct Timing {
    double batch_ms = 0, alone_ms = 0;
    int samples = 0;
  };
  std::map<std::string, Timing> timing;
  for (const auto& q : presets) {
    if (!measure_time) break;
    auto s = settings_for(q, api::Model::Physical, envs[0], time_size);
    const bool reference = q.preset == "reference";
    if (reference && !time_reference) continue;
    std::vector<double> batch, alone;
    int samples = 0;
    if (!reference) {
      render({jobs[0]}, s);  // warm: pipeline and environment prefilter
      // Monte Carlo batches take minutes: one run (the per-swatch figure averages 14 swatches).
      const int n = q.integrator == api::Integrator::MonteCarlo ? 1 : runs;
      for (int r = 0; r < n; ++r) {
        auto b = render(jobs, s);
        batch.push_back((b.prepare_ms + b.render_ms) / jobs.size());
        samples = std::max(samples, b.samples);
      }
    }
    // Alone: a few panel materials one by one (the reference: one, once; it takes a minute).
    for (std::size_t m = 0; m < jobs.size();
         m += reference ? jobs.size() : std::max<std::size_t>(1, jobs.size() / 5)) {
      auto a = render({jobs[m + (reference ? 4 : 0)]}, s);
      alone.push_back(a.prepare_ms + a.render_ms);
      samples = std::max(samples, a.samples);
    }
    timing[q.preset] = {median(batch), median(alone), samples};
    std::fprintf(stderr, "%-9s %8.2f ms/swatch in a batch of %zu, %8.2f ms alone (%d spp)\n",
                 q.preset.c_str(), median(batch), jobs.size(), median(alone), samples);
  }

  // ---- error against the reference, per environment and model
  const std::string stem = panel_name == "glass" ? "/quality-glass" : "/quality";
  std::ofstream csv(out + stem + ".csv");
  csv << "environment,model,material,preset,ms_per_swatch_batch,ms_alone,rmse_linear,max_linear,"
         "rmse_8bit,psnr_8bit,share_off_1_255\n";
  std::ostringstream detail;
  std::map<std::string, std::vector<Worst>> worst8;  // preset -> per (env, model)
  bool ladder_monotone = true, final_ok = true;
  std::string ladder_notes;
  for (const auto& env : envs)
    for (api::Model model : {api::Model::Physical, api::Model::Gltf}) {
      if (quick && model == api::Model::Gltf) continue;
      const auto t0 = std::chrono::steady_clock::now();
      const auto ref_settings = settings_for(presets.back(), model, env, error_size);
      std::vector<std::string> cached(jobs.size());
      bool all_cached = !cache.empty();
      compute::RenderResult ref;
      ref.linear.resize(jobs.size());
      ref.display.resize(jobs.size());
      for (std::size_t m = 0; m < jobs.size() && !cache.empty(); ++m) {
        const std::string key = env.name + "|" + api::to_string(model) + "|" +
                                std::to_string(error_size) + "|" + materials[m].name + "|" +
                                reference_key(presets.back());
        char name[32];
        std::snprintf(name, sizeof name, "/%016zx.ref", std::hash<std::string>{}(key));
        cached[m] = cache + name;
        all_cached = all_cached && read_cached(cached[m], ref.linear[m], ref.display[m], ref);
      }
      if (!all_cached) {
        ref = render(jobs, ref_settings);
        for (std::size_t m = 0; m < jobs.size() && !cache.empty(); ++m)
          write_cached(cached[m], ref.linear[m], ref.display[m], ref);
      }
      const double ref_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::fprintf(stderr, "reference %s/%s: %d spp, RMS standard error %.4f (max %.3f), %.1f s\n",
                   env.name.c_str(), api::to_string(model), ref.samples, ref.std_error_rms,
                   ref.std_error_max, ref_s);
      detail << "\n### " << env.name << ", model=" << api::to_string(model)
             << "\n\nReference: " << ref.samples
             << " samples per pixel, RMS relative standard error " << ref.std_error_rms
             << " (largest pixel " << ref.std_error_max << "), " << error_size << " x "
             << error_size << ".\n\n| material |";
      for (std::size_t p = 0; p + 1 < presets.size(); ++p)
        detail << " " << presets[p].preset << " |";
      detail << "\n|---|";
      for (std::size_t p = 0; p + 1 < presets.size(); ++p) detail << "---|";
      detail << "\n";
      std::vector<std::vector<Errors>> errs(presets.size() - 1);
      for (std::size_t p = 0; p + 1 < presets.size(); ++p) {
        auto r = render(jobs, settings_for(presets[p], model, env, error_size));
        for (std::size_t m = 0; m < jobs.size(); ++m) {
          Errors e = compare(r.linear[m], r.display[m], ref.linear[m], ref.display[m]);
          errs[p].push_back(e);
          const auto& t = timing[presets[p].preset];
          csv << env.name << "," << api::to_string(model) << "," << materials[m].name << ","
              << presets[p].preset << "," << t.batch_ms << "," << t.alone_ms << "," << e.rmse_linear
              << "," << e.max_linear << "," << e.rmse8 << "," << e.psnr8 << "," << e.share_off
              << "\n";
          std::fprintf(
              stderr, "  %-9s %-32s %6.2f/255%s\n", presets[p].preset.c_str(),
              materials[m].name.c_str(), e.rmse8,
              rings ? ring_report(r.display[m], ref.display[m], ref.linear[m], error_size).c_str()
                    : "");
        }
        std::fprintf(stderr, "%s %s/%s: %d spp, standard error %.4f, %.1f ms\n",
                     presets[p].preset.c_str(), env.name.c_str(), api::to_string(model), r.samples,
                     r.std_error_rms, r.prepare_ms + r.render_ms);
      }
      for (std::size_t m = 0; m < jobs.size(); ++m) {
        detail << "| " << materials[m].name << " |";
        for (std::size_t p = 0; p + 1 < presets.size(); ++p) {
          char cell[96];
          std::snprintf(cell, sizeof cell, " %.2f/255, %.1f%% > 1/255 |", errs[p][m].rmse8,
                        100 * errs[p][m].share_off);
          detail << cell;
          if (p > 0 && errs[p][m].rmse8 >= errs[p - 1][m].rmse8) {
            ladder_monotone = false;
            ladder_notes += "- " + env.name + "/" + api::to_string(model) + ", " +
                            materials[m].name + ": " + presets[p].preset + " is not better than " +
                            presets[p - 1].preset + "\n";
          }
        }
        detail << "\n";
        for (std::size_t p = 0; p + 1 < presets.size(); ++p)
          if (presets[p].preset == "final" && errs[p][m].rmse8 > 1.0) {
            final_ok = false;
            ladder_notes += "- " + env.name + "/" + api::to_string(model) + ", " +
                            materials[m].name + ": final's 8-bit RMSE is " +
                            std::to_string(errs[p][m].rmse8) + "/255\n";
          }
      }
      for (std::size_t p = 0; p + 1 < presets.size(); ++p) {
        double w = 0;
        for (const auto& e : errs[p]) w = std::max(w, e.rmse8);
        worst8[presets[p].preset].push_back(
            {env.name + "/" + api::to_string(model), env.image != nullptr, w});
      }
    }

  const double draft = timing["draft"].batch_ms, preview = timing["preview"].batch_ms;
  std::ostringstream md;
  std::string command = "build/tests/bench/bench_quality";
  for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];
  md << "Generated by `" << command << "` (then `/usr/bin/python3 tests/bench/plot_quality.py "
     << out << stem << ".csv " << out << stem
     << ".png`). Machine: 2-core x86_64 "
        "Debian 12 container, Mesa 22.3.6 lavapipe (llvmpipe, LLVM 15, 256-bit), noisy: medians of "
     << runs << " runs.\n\n"
     << "Split-sum presets: medians of " << runs
     << " runs; Monte Carlo presets: one run (a batch takes minutes).\n\n"
     << "Time: `render` of Server-Timing (prepare + dispatches, no tone map or encode), per "
        "swatch, "
     << time_size << " x " << time_size << ", in one batch of the " << jobs.size()
     << " panel materials and alone. Error: against `reference` of the same material model and "
        "environment at "
     << error_size << " x " << error_size
     << " (the sphere's pixels only, over black), 8-bit after PBR Neutral + sRGB.\n\n"
     << "| preset | integrator | samples/pixel | ms/swatch (batch) | ms/swatch (alone) | worst "
        "8-bit RMSE over the panel, per environment x model |\n"
     << "|---|---|---|---|---|---|\n";
  for (const auto& q : presets) {
    md << "| " << q.preset << " | " << integrator_label(q)
       << (q.precision == api::Precision::Fp64 ? ", fp64" : "") << " | " << timing[q.preset].samples
       << " | "
       << (q.preset == "reference" ? std::string("not measured")
                                   : std::to_string(timing[q.preset].batch_ms))
       << " | " << timing[q.preset].alone_ms << " | ";
    if (q.preset == "reference")
      md << "0 (the yardstick)";
    else
      for (const auto& w : worst8[q.preset]) {
        char b[32];
        std::snprintf(b, sizeof b, "%.2f/255 ", w.rmse8);
        md << b;
      }
    md << " |\n";
  }
  md << "\nColumns of the last cell: ";
  for (const auto& env : envs) md << env.name << "/physical, " << env.name << "/gltf; ";
  md << "\n\n## Ladder conditions\n\n"
     << "- every step up lowers every panel material's error: "
     << (ladder_monotone ? "**holds**" : "**does not hold**") << "\n"
     << "- `final` within 1/255 8-bit RMSE of `reference` on every panel material: "
     << (final_ok ? "**holds**" : "**does not hold**") << "\n"
     << "- `draft` at most half of `preview`'s render time: ";
  if (draft > 0)
    md << draft << " vs " << preview << " ms/swatch, ratio " << draft / preview << ": "
       << (draft <= 0.5 * preview ? "**holds**" : "**does not hold**") << "\n";
  else
    md << "`draft` is a deprecated alias of `preview` (api/quality.cpp), not measured\n";
  if (!ladder_notes.empty()) md << "\nWhere not:\n" << ladder_notes;
  md << "\n" << targets_report(presets, timing, worst8);
  md << "\n## Presets\n\n| preset | parameters |\n|---|---|\n";
  for (const auto& q : presets)
    md << "| " << q.preset << " | `" << api::quality_json(q).dump() << "` |\n";
  md << "\n## Per material (8-bit RMSE, share of pixels off by more than 1/255)\n" << detail.str();
  write_generated(out + stem + ".md",
                  panel_name == "glass" ? "The quality ladder of glass, measured"
                                        : "The quality ladder, measured",
                  md.str());
  std::fprintf(stderr, "wrote %s%s.md and .csv\n", out.c_str(), stem.c_str());
  return 0;
}
