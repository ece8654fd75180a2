// Numerical stability at the extremes, property style, through the real renderer on lavapipe:
// every image of a sweep over (material parameter x value) x (preset, precision, model,
// environment) must be finite and non-negative, stay under the physical bound of its setup
// (silhouette pixels included), lie in the furnace reference interval under `white`, match its
// neighbour where the input is continuous, and grow with ior where reflectance must.
//
// The sweep is data: `axes()` is the table of parameters (a row = name, values, how a value is
// set on a job) and `families()` the generator of cases (one axis swept over a few base
// materials: one-at-a-time from each base, or crossed with other axes by listing the crossed
// values as the bases). A new parameter joins by adding a row to `axes()`.
//
// Monte Carlo presets run with a small sample budget (stability, not convergence) on a smaller
// image, 32 x 32 (kMonteCarloSize; the split sum runs at 64 x 64): a quarter of the pixels, the
// same checks on each, silhouette pixels down to N.V -> 0 included, at a quarter of the cost.
// quality.samples = 24, target_error = 0. The renderer rounds up to whole batches, 2 batches
// of 16 = 32 samples, and two batches make it compute RenderResult::std_error_rms, which is NaN
// exactly when a pixel accumulated a NaN: the resolve clamps max(0, x), which turns NaN into 0,
// so the image alone would hide it.
//
// SWATCHD_SWEEP_REPORT=<path> writes the findings as Markdown (docs/stability.md is that file):
// stability_findings.hpp holds them and the tolerances, stability_report.hpp writes them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "api/material.hpp"
#include "tests/compute/albedo.hpp"
#include "tests/compute/render_fixture.hpp"
#include "tests/compute/stability_findings.hpp"
#include "tests/compute/stability_report.hpp"

namespace swatchd::compute {
// compute/environment.hpp (not included: it pulls in the Vulkan device types, which the
// renderer builds with private defines): the built-in maps, to read the studio's peak radiance.
std::shared_ptr<const EnvironmentImage> make_builtin_environment(const std::string& name);
}  // namespace swatchd::compute

namespace swatchd::test {
namespace {

using namespace sweep;  // the findings, tolerances and report of this sweep

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// ---- The axes: one row per parameter ---------------------------------------------------------

struct Value {
  double v;
  std::string label;
};

struct Axis {
  std::string name;
  std::vector<Value> values;
  std::function<void(compute::SwatchJob&, double)> set;
};

std::vector<Value> plain_values(std::initializer_list<double> vs) {
  std::vector<Value> out;
  for (double v : vs) out.push_back({v, fmt(v, "%.6g")});
  return out;
}

const std::vector<Axis>& axes() {
  static const std::vector<Axis> table = {
      {"ior",
       {{0, "0 (infinite mode)"},
        {1, "1"},
        {1 + 1e-7, "1+1e-7"},
        {1 + 1e-4, "1+1e-4"},
        {1.0001, "1.0001"},
        {1.33, "1.33"},
        {1.5, "1.5"},
        {2.42, "2.42"},
        {3, "3"},
        {10, "10"},
        {100, "100"},
        {1e4, "1e4"},
        {1e8, "1e8"},
        {1e30, "1e30"},
        {FLT_MAX, "FLT_MAX"}},
       [](compute::SwatchJob& j, double v) { j.ior = v, j.material.ior = v; }},
      // 0.0099 / 0.012: either side of the Monte Carlo mirror threshold (alpha 1e-4).
      {"roughness", plain_values({0, 1e-6, 1e-3, 0.0099, 0.012, 0.045, 0.5, 1}),
       [](compute::SwatchJob& j, double v) { j.material.roughness = float(v); }},
      {"metallic", plain_values({0, 1}),
       [](compute::SwatchJob& j, double v) { j.material.metallic = float(v); }},
      {"base colour", plain_values({0, 1}),
       [](compute::SwatchJob& j, double v) {
         j.material.base_color = {float(v), float(v), float(v), 1};
       }},
      {"specular", plain_values({0, 1}),
       [](compute::SwatchJob& j, double v) { j.material.specular = float(v); }},
      {"specularColor", plain_values({0, 1, 1000}),
       [](compute::SwatchJob& j, double v) {
         j.material.specular_color = {float(v), float(v), float(v)};
       }},
      // 0: no emission; otherwise emissiveFactor 1 with KHR_materials_emissive_strength v.
      {"emissive strength", plain_values({0, 1e4}),
       [](compute::SwatchJob& j, double v) {
         const float f = v > 0 ? 1.0f : 0.0f;
         j.material.emissive = {f, f, f};
         j.material.emissive_strength = v > 0 ? float(v) : 1.0f;
       }},
  };
  return table;
}

const Axis& axis(const std::string& name) {
  for (const Axis& a : axes())
    if (a.name == name) return a;
  std::abort();
}

// ---- The cases: families of (axis, base materials) -------------------------------------------

struct Slot {
  std::string label;
  compute::SwatchJob job;
};

Slot base_slot(const std::string& label, float base, float metallic, float roughness) {
  Slot s{label, {plain_material(base, metallic, roughness), api::kDefaultIor}};
  s.job.material.ior = api::kDefaultIor;
  return s;
}

struct Family {
  std::string name;
  const Axis* axis;
  std::vector<Slot> slots;  // each slot x each value of the axis is one case
};

enum class Tier { Full, MonteCarlo, Size };

// The image sizes of the sweep: the split sum at 64 x 64, Monte Carlo (32 samples per pixel,
// ~0.2 s per swatch at 64 x 64 on two cores, a third of that at 32 x 32) smaller.
constexpr int kSplitSumSize = 64;
constexpr int kMonteCarloSize = 32;

// Full: the split-sum presets (cheap). MonteCarlo: fewer base materials, kMonteCarloSize.
// Size: 16 and 2048 pixels, a handful of swatches.
std::vector<Family> families(Tier tier, int size_px = kSplitSumSize) {
  std::vector<Family> out;
  std::vector<Slot> bases = {base_slot("white dielectric r0.5", 1, 0, 0.5f)};
  if (tier != Tier::MonteCarlo) {
    bases.push_back(base_slot("white dielectric r0", 1, 0, 0));
    bases.push_back(base_slot("white metal r0.5", 1, 1, 0.5f));
  }
  if (tier == Tier::Size) {
    bases.push_back(base_slot("black dielectric r0", 0, 0, 0));
    bases.push_back(base_slot("black dielectric r0.012", 0, 0, 0.012f));
    // 2048 x 2048 costs ~1.3 s per swatch: the three with the steepest grazing behaviour.
    if (size_px > 1024) bases = {bases[1], bases[2], bases[4]};
    static const Axis one_ior{"size run", {{1.5, "ior 1.5"}}, [](compute::SwatchJob& j, double v) {
                                j.ior = v, j.material.ior = v;
                              }};
    return {{"size", &one_ior, bases}};
  }
  for (const Axis& a : axes()) out.push_back({"one-at-a-time", &a, bases});

  // ior x roughness x metallic for the black dielectric (base colour 0: the specular lobe alone).
  Family black{"black: ior x roughness x metallic", &axis("ior"), {}};
  const std::vector<double> rough_full = {0, 1e-6, 1e-3, 0.0099, 0.012, 0.045, 0.5, 1};
  const std::vector<double> rough_mc = {0, 0.012, 0.5};  // the mirror, just above it, rough
  for (double m : tier == Tier::MonteCarlo ? std::vector<double>{0} : std::vector<double>{0, 1})
    for (double r : tier == Tier::MonteCarlo ? rough_mc : rough_full)
      black.slots.push_back(base_slot("black m" + fmt(m) + " r" + fmt(r), 0, float(m), float(r)));
  out.push_back(black);

  // specularColor x ior: f0 = min(f0_ior specularColor, 1) saturates at 1000.
  Family spec{"specularColor x ior", &axis("ior"), {}};
  for (double sc :
       tier == Tier::MonteCarlo ? std::vector<double>{1000} : std::vector<double>{0, 1, 1000})
    for (const Slot& b : tier == Tier::MonteCarlo
                             ? std::vector<Slot>{base_slot("black r0", 0, 0, 0)}
                             : std::vector<Slot>{base_slot("black r0", 0, 0, 0),
                                                 base_slot("white r0.5", 1, 0, 0.5f)}) {
      Slot s = b;
      s.label = "specularColor " + fmt(sc) + ", " + b.label;
      axis("specularColor").set(s.job, sc);
      spec.slots.push_back(s);
    }
  out.push_back(spec);
  return out;
}

// ---- Setups: preset x precision x model x environment ----------------------------------------

struct Environment {
  std::string name;
  std::shared_ptr<const compute::EnvironmentImage> custom;
  double peak = 1;  // the largest radiance of any texel: the bound of every filtered lookup
  bool furnace = false;
};

// The very high dynamic range environment: black, and a sun of radiance 1e5 covering the few
// texels within 0.4 degrees of a direction upper left, in front (it lights the visible side).
std::shared_ptr<const compute::EnvironmentImage> sun_environment() {
  auto img = std::make_shared<compute::EnvironmentImage>();
  img->width = 1024;
  img->height = 512;
  img->key = "test:stability-sweep:sun-1e5-v1";
  img->rgb.assign(std::size_t(img->width) * img->height * 3, 0.0f);
  const double sx = -0.5, sy = 0.6, sz = 0.62, sl = std::sqrt(sx * sx + sy * sy + sz * sz);
  const double cos_radius = std::cos(0.4 * M_PI / 180);
  int lit = 0;
  for (int y = 0; y < img->height; ++y)
    for (int x = 0; x < img->width; ++x) {
      const double u = (x + 0.5) / img->width, v = (y + 0.5) / img->height;
      const double phi = (u - 0.5) * 2 * M_PI, theta = v * M_PI;
      // The Khronos sample viewer's convention, as every map given to the renderer.
      const double dx = std::sin(theta) * std::cos(phi), dy = std::cos(theta),
                   dz = std::sin(theta) * std::sin(phi);
      if ((dx * sx + dy * sy + dz * sz) / sl >= cos_radius) {
        for (int c = 0; c < 3; ++c) img->rgb[(std::size_t(y) * img->width + x) * 3 + c] = 1e5f;
        ++lit;
      }
    }
  EXPECT_GT(lit, 0);
  return img;
}

const std::vector<Environment>& environments() {
  static const std::vector<Environment> envs = [] {
    double studio_peak = 0;
    const auto studio = compute::make_builtin_environment("studio");
    for (float v : studio->rgb) studio_peak = std::max(studio_peak, double(v));
    return std::vector<Environment>{{"white", nullptr, 1.0, true},
                                    {"studio", nullptr, studio_peak, false},
                                    {"sun 1e5", sun_environment(), 1e5, false}};
  }();
  return envs;
}

struct RenderSetup {
  std::string preset;
  api::Quality quality;
  api::Model model;
  const Environment* env;
  int size = kSplitSumSize;
  bool size_run = false;  // one of the size runs (16, 2048): recorded by size, not by class
  bool monte_carlo() const { return quality.integrator == api::Integrator::MonteCarlo; }
  std::string integrator() const { return monte_carlo() ? "Monte Carlo" : "split sum"; }
  std::string name() const {
    std::string n = preset;
    if (monte_carlo()) n += quality.precision == api::Precision::Fp64 ? " fp64" : " fp32";
    n += std::string(model == api::Model::Physical ? " physical " : " gltf ") + env->name;
    if (size_run) n += " " + std::to_string(size) + "px";
    return n;
  }
  compute::RenderSettings settings() const {
    compute::RenderSettings s;
    s.size = size;
    s.model = model;
    s.environment = env->custom ? env->custom->key : env->name;
    s.custom_environment = env->custom;
    s.background.kind = api::Background::Kind::Transparent;  // rgb = sphere only, alpha = coverage
    s.want_display = true;
    s.want_linear = true;
    s.quality = quality;
    return s;
  }
};

// The quality variants of a preset: fp32 and fp64 for the Monte Carlo presets, as swept.
std::vector<api::Quality> variants(const std::string& preset) {
  api::Quality q = *api::quality_preset(preset);
  // draft is a deprecated alias of preview: its setups keep the `lighting=draft` knob covered.
  if (preset == "draft") q.lighting = api::Lighting::Draft;
  if (q.integrator != api::Integrator::MonteCarlo) return {q};
  q.samples = 24;  // -> 2 batches of 16 (see the top of the file)
  q.target_error = 0;
  std::vector<api::Quality> out;
  for (api::Precision p : {api::Precision::Fp32, api::Precision::Fp64}) {
    q.precision = p;
    out.push_back(q);
  }
  return out;
}

// ---- Scene geometry per pixel (independent of the shaders) -----------------------------------

struct PixelGeometry {
  int i0 = 0, i1 = 0;      // lookup-grid points bracketing every N.V the pixel can see
  bool reachable = false;  // the pixel square touches the sphere's silhouette disc
  bool full = false;       // entirely inside the silhouette
  double mu_centre = -1;   // N.V at the pixel centre (-1: miss)
};

// N.V where the camera ray through image radius rho (pixels from the centre) hits the sphere.
double mu_at_radius(double rho, int size) {
  const double t = std::tan(15.0 * M_PI / 180.0);
  double dx = 2.0 * rho / size * t, dz = -1.0;
  const double len = std::sqrt(dx * dx + dz * dz);
  dx /= len, dz /= len;
  const double oz = 4.0, b = oz * dz, disc = b * b - (oz * oz - 1.0);
  if (disc <= 0) return -1;
  const double tt = -b - std::sqrt(disc);
  const double px = tt * dx, pz = oz + tt * dz;
  return std::max(0.0, -(px * dx + pz * dz));
}

struct Geometry {
  int size = 0;
  double silhouette = 0;  // radius in pixels
  std::vector<PixelGeometry> px;
};

const Geometry& geometry(int size) {
  static std::mutex mutex;
  static std::map<int, Geometry> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(size);
  if (it != cache.end()) return it->second;
  Geometry g;
  g.size = size;
  g.silhouette = 0.5 * size * std::tan(std::asin(0.25)) / std::tan(15.0 * M_PI / 180.0);
  g.px.resize(std::size_t(size) * size);
  const double h = 0.5 * size;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double cx = std::abs(x + 0.5 - h), cy = std::abs(y + 0.5 - h);
      const double rho_min = std::hypot(std::max(cx - 0.5, 0.0), std::max(cy - 0.5, 0.0));
      const double rho_max = std::hypot(cx + 0.5, cy + 0.5);
      PixelGeometry& p = g.px[std::size_t(y) * size + x];
      p.reachable = rho_min < g.silhouette + 1e-3;
      p.full = rho_max < g.silhouette - 1e-3;
      p.mu_centre = std::hypot(cx, cy) < g.silhouette ? mu_at_radius(std::hypot(cx, cy), size) : -1;
      if (!p.reachable) continue;
      // The analytic-coverage kernel shades a silhouette pixel no farther out than R - 0.01 px.
      const double mu_hi = mu_at_radius(std::min(rho_min, g.silhouette - 0.02), size);
      const double mu_lo = p.full ? mu_at_radius(rho_max, size) : 0.0;
      p.i0 = std::clamp(int(std::floor(mu_lo * (albedo::kGrid - 1))), 0, albedo::kGrid - 1);
      p.i1 = std::clamp(int(std::ceil(mu_hi * (albedo::kGrid - 1))), 0, albedo::kGrid - 1);
    }
  return cache.emplace(size, std::move(g)).first->second;
}

// ---- Recording findings --------------------------------------------------------------------

struct CaseKey {
  const Family* family;
  std::size_t slot, value;
  std::string klass() const {
    return family->axis->name + " = " + family->axis->values[value].label;
  }
  std::string label() const {
    return family->name + " / " + family->slots[slot].label + " / " + klass();
  }
};

// Records one check's result for a case in every table it belongs to.
void record(const RenderSetup& setup, const CaseKey& k, Check c, const Worst& w,
            bool silhouette_row, const Worst* silhouette) {
  SweepFindings& r = findings();
  std::lock_guard<std::mutex> lock(r.mutex);
  const std::string integ = setup.integrator();
  const std::string klass = setup.size_run ? "size = " + std::to_string(setup.size) : k.klass();
  if (std::find(r.class_order.begin(), r.class_order.end(), klass) == r.class_order.end())
    r.class_order.push_back(klass);
  r.add(r.by_class, klass, integ, c, w);
  r.add(r.by_setup, setup.name(), integ, c, w);
  if (w.failures)
    r.failing.insert(std::string(kCheckNames[c]) + ": " + klass + ": " + setup.name());
  if (silhouette_row && silhouette)
    r.add(r.by_region, "silhouette pixels (N.V -> 0)", integ, c, *silhouette);
  if (silhouette_row) r.add(r.by_region, "all pixels", integ, c, w);  // every pixel
}

// ---- Checks of one image ---------------------------------------------------------------------

albedo::Grey grey_of(const compute::SwatchJob& j) {
  albedo::Grey g;
  g.base = std::clamp(double(j.material.base_color[0]), 0.0, 1.0);
  g.metallic = std::clamp(double(j.material.metallic), 0.0, 1.0);
  g.roughness = std::clamp(double(j.material.roughness), 0.0, 1.0);
  // As the renderer: f0 of the ior in double, rounded to float, then min(f0 specularColor, 1).
  g.f0 = std::min(double(float(api::dielectric_f0(j.ior))) * double(j.material.specular_color[0]),
                  1.0);
  g.weight = std::clamp(double(j.material.specular), 0.0, 1.0);
  return g;
}

double emissive_of(const compute::SwatchJob& j) {
  return double(std::min(j.material.emissive[0] * j.material.emissive_strength, 1e30f));
}

struct ImageFindings {
  Worst finite, bound, reference, mean;
  Worst finite_sil, bound_sil, reference_sil;  // the same, silhouette pixels only
  std::vector<std::string> failures;           // first few, for the test log
};

ImageFindings check_image(const RenderSetup& setup, const compute::SwatchJob& job,
                          const compute::LinearImage& img, const std::string& label) {
  ImageFindings f;
  const Geometry& g = geometry(setup.size);
  const bool mc = setup.monte_carlo();
  const auto model =
      setup.model == api::Model::Physical ? albedo::Model::Physical : albedo::Model::Gltf;
  const albedo::Grey m = grey_of(job);
  const albedo::Envelope env = albedo::envelope(m, model);
  const double e = emissive_of(job);
  const double peak = setup.env->peak;
  const double tol_e = e * (mc ? kTol.mc_emissive : kTol.split_emissive) / peak;
  // Under white, base colour 1 with model=physical is exactly 1 whatever the other parameters.
  const bool identity = model == albedo::Model::Physical && m.base == 1.0;
  const double tol_ref_px = (mc         ? kTol.mc_pixel
                             : identity ? kTol.split_identity
                                        : kTol.split_lut) +
                            tol_e;
  const double tol_bound_px = (mc                                 ? kTol.mc_pixel
                               : model == albedo::Model::Physical ? kTol.split_identity
                                                                  : kTol.split_lut) +
                              tol_e;
  double sum = 0, sum_lo = 0, sum_hi = 0;
  long covered = 0, bad = 0, bad_sil = 0;
  f.finite.images = f.bound.images = f.reference.images = 1;
  auto fail = [&](const std::string& what) {
    if (f.failures.size() < 4) f.failures.push_back(label + ": " + what);
  };
  for (int y = 0; y < setup.size; ++y)
    for (int x = 0; x < setup.size; ++x) {
      const PixelGeometry& p = g.px[std::size_t(y) * setup.size + x];
      const float* v = &img.rgba[(std::size_t(y) * setup.size + x) * 4];
      const bool sil = p.reachable && !p.full;
      auto where = [&] { return "(" + std::to_string(x) + "," + std::to_string(y) + ")"; };
      bool ok = true;
      for (int c = 0; c < 4; ++c) ok = ok && std::isfinite(v[c]) && v[c] >= 0;
      ok = ok && v[3] <= 1.0f;
      if (!ok) {
        ++bad;
        if (sil) ++bad_sil;
        fail("non-finite or negative at " + where() + ": " + fmt(v[0]) + " " + fmt(v[1]) + " " +
             fmt(v[2]) + " " + fmt(v[3]));
        continue;
      }
      const double a = v[3];
      if (a == 0) {  // nothing covered: nothing may be drawn
        const double lit = std::max({v[0], v[1], v[2]});
        if (lit > 0) {
          f.bound.add(1e30, tol_bound_px, where() + " light where nothing is covered");
          fail("light where the sphere is not: " + where());
        }
        continue;
      }
      if (!p.reachable) {
        fail("coverage " + fmt(a) + " outside the silhouette at " + where());
        f.bound.add(1e30, tol_bound_px, where() + " coverage outside the silhouette");
        continue;
      }
      // Un-premultiplied: the mean shading of the covered part (exact for the split sum; for
      // Monte Carlo the mean of the a x 32 samples that hit, so its noise grows as 1/sqrt(hits):
      // the per-pixel tolerance is scaled by sqrt(32 / hits), a silhouette pixel hit by one
      // sample is a one-sample estimate).
      const double c = std::max({v[0], v[1], v[2]}) / a;
      const double noise = mc ? std::sqrt(32.0 / std::max(1.0, std::round(a * 32))) : 1.0;
      const double tol_ref = tol_ref_px * noise, tol_bound = tol_bound_px * noise;
      const double s = (c - e) / peak;  // albedo units
      const auto [lo, hi] = env.range(p.i0, p.i1);
      const double bound_hi =
          setup.env->furnace ? (model == albedo::Model::Physical ? 1.0 : hi) : env.max_hi;
      auto w = [&] {
        return where() + (p.mu_centre >= 0 ? " N.V " + fmt(p.mu_centre, "%.3f") : " (silhouette)");
      };
      const double dev_bound = s - bound_hi;
      f.bound.add(dev_bound, tol_bound, w);
      if (sil) f.bound_sil.add(dev_bound, tol_bound, w);
      if (dev_bound > tol_bound)
        fail("bound: " + fmt(s) + " > " + fmt(bound_hi) + " + " + fmt(tol_bound) + " at " + w());
      if (setup.env->furnace) {
        const double dev_ref = std::max(lo - s, s - hi);
        f.reference.add(dev_ref, tol_ref, w);
        if (sil) f.reference_sil.add(dev_ref, tol_ref, w);
        if (dev_ref > tol_ref)
          fail("reference: " + fmt(s, "%.6g") + " outside [" + fmt(lo, "%.6g") + ", " +
               fmt(hi, "%.6g") + "] +- " + fmt(tol_ref) + " at " + w());
        if (p.full) sum += s, sum_lo += lo, sum_hi += hi, ++covered;
      }
    }
  f.finite.add(double(bad), 0, bad ? "non-finite/negative values" : "");
  f.finite_sil.add(double(bad_sil), 0, "");
  f.finite_sil.images = 1;
  f.bound_sil.images = f.bound_sil.ratio > -1e300 ? 1 : 0;
  f.reference_sil.images = f.reference_sil.ratio > -1e300 ? 1 : 0;
  if (setup.env->furnace && covered > 0) {
    // The mean over the fully covered pixels: Monte Carlo noise averages out, a bias (or NaN
    // pixels that the resolve turned to 0) does not.
    const double mean = sum / covered, mlo = sum_lo / covered, mhi = sum_hi / covered;
    const double dev = std::max(mlo - mean, mean - mhi);
    const double tol = (mc ? kTol.mc_mean : tol_ref_px - tol_e) + tol_e;
    f.mean.images = 1;
    f.mean.add(dev, tol,
               "image mean " + fmt(mean, "%.5f") + " vs [" + fmt(mlo, "%.5f") + ", " +
                   fmt(mhi, "%.5f") + "]");
    if (dev > tol)
      fail("mean reference: " + fmt(mean, "%.6g") + " outside [" + fmt(mlo) + ", " + fmt(mhi) +
           "] +- " + fmt(tol));
  }
  for (Worst* w :
       {&f.finite, &f.bound, &f.reference, &f.mean, &f.bound_sil, &f.reference_sil, &f.finite_sil})
    if (w->ratio > 1) w->failures = 1;
  if (bad) f.finite.failures = 1;
  if (bad_sil) f.finite_sil.failures = 1;
  if (!setup.env->furnace) f.reference.images = 0;
  return f;
}

// ---- Rendering a setup: rounds of jobs, one render call per round ----------------------------

struct Rendered {
  double render_seconds = 0;
  std::vector<std::vector<std::vector<compute::LinearImage>>> linear;  // [family][slot][value]
  std::vector<std::vector<std::vector<compute::DisplayImage>>> display;
};

// Round k renders value k of every family that has one, families ordered longest first, so
// that a (family, slot) keeps the same job index in every round: the Monte Carlo kernel seeds
// its sequences by pixel and job index, so neighbouring values of an axis see the same random
// numbers and continuity / monotonicity compare like with like.
Rendered render_setup(const RenderSetup& setup, std::vector<Family>& fams,
                      std::vector<std::string>& errors,
                      std::function<void(compute::SwatchJob&)> tweak = nullptr) {
  std::stable_sort(fams.begin(), fams.end(), [](const Family& a, const Family& b) {
    return a.axis->values.size() > b.axis->values.size();
  });
  Rendered out;
  out.linear.resize(fams.size());
  out.display.resize(fams.size());
  std::size_t rounds = 0;
  for (std::size_t f = 0; f < fams.size(); ++f) {
    out.linear[f].resize(fams[f].slots.size());
    out.display[f].resize(fams[f].slots.size());
    rounds = std::max(rounds, fams[f].axis->values.size());
  }
  for (std::size_t k = 0; k < rounds; ++k) {
    std::vector<compute::SwatchJob> jobs;
    std::vector<std::pair<std::size_t, std::size_t>> where;
    for (std::size_t f = 0; f < fams.size() && fams[f].axis->values.size() > k; ++f)
      for (std::size_t s = 0; s < fams[f].slots.size(); ++s) {
        compute::SwatchJob j = fams[f].slots[s].job;
        fams[f].axis->set(j, fams[f].axis->values[k].v);
        if (tweak) tweak(j);
        jobs.push_back(j);
        where.push_back({f, s});
      }
    const auto t_render = Clock::now();
    auto r = shared_renderer().render({jobs, setup.settings()});
    out.render_seconds += seconds_since(t_render);
    {
      std::lock_guard<std::mutex> lock(findings().mutex);
      ++findings().renders;
    }
    if (!r) {
      errors.push_back(setup.name() + " round " + std::to_string(k) + ": " + r.error().detail);
      continue;
    }
    if (setup.monte_carlo() && !std::isfinite(r->std_error_rms)) {
      // Find the first job with a NaN accumulator: a prefix of the round renders its jobs with
      // the same indices and random numbers, so bisect on the prefix length.
      std::size_t lo = 0, hi = jobs.size();  // invariant: prefix hi has it, prefix lo does not
      while (hi - lo > 1) {
        const std::size_t mid = (lo + hi) / 2;
        auto rp = shared_renderer().render({{jobs.begin(), jobs.begin() + mid}, setup.settings()});
        if (rp && !std::isfinite(rp->std_error_rms))
          hi = mid;
        else
          lo = mid;
      }
      const auto [f, s] = where[hi - 1];
      errors.push_back(setup.name() + ": NaN accumulated (std_error_rms " + fmt(r->std_error_rms) +
                       "), first at " + fams[f].name + " / " + fams[f].slots[s].label + " / " +
                       fams[f].axis->name + " = " + fams[f].axis->values[k].label);
    }
    if (setup.monte_carlo() && r->samples != 32)
      errors.push_back(setup.name() + ": expected 32 samples, got " + std::to_string(r->samples));
    for (std::size_t i = 0; i < jobs.size(); ++i) {
      const auto [f, s] = where[i];
      out.linear[f][s].resize(fams[f].axis->values.size());
      out.display[f][s].resize(fams[f].axis->values.size());
      out.linear[f][s][k] = std::move(r->linear[i]);
      out.display[f][s][k] = std::move(r->display[i]);
    }
  }
  return out;
}

// ---- Continuity and monotonicity --------------------------------------------------------------

struct Neighbours {
  std::string axis;
  double value, reference;  // `value` must render like `reference`
  std::string klass;
};
const std::vector<Neighbours>& neighbour_pairs() {
  static const std::vector<Neighbours> pairs = {
      {"ior", 1 + 1e-7, 1, "continuity: ior 1+1e-7 ~ ior 1"},
      {"ior", 1 + 1e-4, 1, "continuity: ior 1+1e-4 ~ ior 1"},
      {"ior", 1e8, 0, "continuity: ior 1e8 ~ ior 0 (infinite mode)"},
      {"roughness", 1e-6, 0, "continuity: roughness 1e-6 ~ roughness 0"},
  };
  return pairs;
}

std::size_t value_index(const Axis& a, double v) {
  for (std::size_t i = 0; i < a.values.size(); ++i)
    if (a.values[i].v == v) return i;
  std::abort();
}

// Largest difference of the 8-bit display values (rgb and alpha), and of the linear values.
std::pair<int, double> display_difference(const compute::DisplayImage& a,
                                          const compute::DisplayImage& b,
                                          const compute::LinearImage& la,
                                          const compute::LinearImage& lb, std::string& where) {
  int worst = 0;
  double worst_lin = 0;
  for (std::size_t i = 0; i < a.rgba.size(); ++i) {
    const int d = std::abs(int(a.rgba[i]) - int(b.rgba[i]));
    if (d > worst) {
      worst = d;
      const std::size_t p = i / 4;
      where = "(" + std::to_string(p % a.width) + "," + std::to_string(p / a.width) + ") byte " +
              std::to_string(int(a.rgba[i])) + " vs " + std::to_string(int(b.rgba[i]));
    }
  }
  for (std::size_t i = 0; i < la.rgba.size() && i < lb.rgba.size(); ++i)
    worst_lin = std::max(worst_lin, double(std::abs(la.rgba[i] - lb.rgba[i])));
  return {worst, worst_lin};
}

// ---- One whole setup -------------------------------------------------------------------------

struct SetupTotals {
  long images = 0, failures = 0;
};

void run_setup(const RenderSetup& setup, Tier tier, SetupTotals& totals) {
  const auto t0 = Clock::now();
  std::vector<Family> fams = families(tier, setup.size);
  std::vector<std::string> errors;
  Rendered r = render_setup(setup, fams, errors);
  for (const std::string& e : errors) ADD_FAILURE() << e;
  totals.failures += long(errors.size());
  std::map<std::string, Worst> per_family_worst;  // for the log line
  long images = 0, failed_images = 0;
  std::vector<std::string> failure_log;

  for (std::size_t f = 0; f < fams.size(); ++f)
    for (std::size_t s = 0; s < fams[f].slots.size(); ++s)
      for (std::size_t k = 0; k < fams[f].axis->values.size(); ++k) {
        const CaseKey key{&fams[f], s, k};
        const compute::LinearImage& img = r.linear[f][s][k];
        if (img.rgba.empty()) continue;  // the render failed (reported above)
        compute::SwatchJob job = fams[f].slots[s].job;
        fams[f].axis->set(job, fams[f].axis->values[k].v);
        ImageFindings fi = check_image(setup, job, img, setup.name() + " / " + key.label());
        record(setup, key, kFinite, fi.finite, true, &fi.finite_sil);
        record(setup, key, kBound, fi.bound, true, &fi.bound_sil);
        if (setup.env->furnace) {
          record(setup, key, kReference, fi.reference, true, &fi.reference_sil);
          record(setup, key, kMean, fi.mean, false, nullptr);
        }
        ++images;
        if (!fi.failures.empty()) {
          ++failed_images;
          for (const std::string& m : fi.failures)
            if (failure_log.size() < 12) failure_log.push_back(m);
        }
      }

  // Continuity: the same slot, the neighbouring value, the same job index.
  for (const Neighbours& n : neighbour_pairs())
    for (std::size_t f = 0; f < fams.size(); ++f) {
      if (fams[f].axis->name != n.axis) continue;
      const std::size_t ka = value_index(*fams[f].axis, n.value),
                        kb = value_index(*fams[f].axis, n.reference);
      for (std::size_t s = 0; s < fams[f].slots.size(); ++s) {
        if (r.display[f][s].size() <= std::max(ka, kb) || r.display[f][s][ka].rgba.empty() ||
            r.display[f][s][kb].rgba.empty())
          continue;
        // A pair is exempt where the physics itself predicts a visible change: f0 grows with
        // specularColor (up to 1000 x) and the sun is 1e5, so ior 1+1e-4 vs 1 can differ by
        // 2.5e-9 x 1000 x 1e5 = 0.25. Exempt: the effective f0 changes by more than 1e-4 of
        // itself and by more than one display step at the steepest part of sRGB (3e-4 linear)
        // at the environment's peak radiance.
        {
          compute::SwatchJob ja = fams[f].slots[s].job, jb = ja;
          fams[f].axis->set(ja, n.value);
          fams[f].axis->set(jb, n.reference);
          const albedo::Grey ga = grey_of(ja), gb = grey_of(jb);
          const double df0 = std::abs(ga.f0 - gb.f0) * ga.weight;
          if (df0 * setup.env->peak > 3e-4 && df0 > 1e-4 * std::max(ga.f0, gb.f0) * ga.weight) {
            std::lock_guard<std::mutex> lock(findings().mutex);
            findings().exempt[n.klass + ": " + setup.env->name + ", " + fams[f].slots[s].label] =
                df0 * setup.env->peak;
            continue;
          }
        }
        std::string where;
        const auto [bytes, lin] = display_difference(r.display[f][s][ka], r.display[f][s][kb],
                                                     r.linear[f][s][ka], r.linear[f][s][kb], where);
        Worst w;
        w.images = 1;
        w.add(bytes, kTol.neighbour_bytes,
              fams[f].name + " / " + fams[f].slots[s].label + " " + where + ", linear " + fmt(lin));
        if (bytes > kTol.neighbour_bytes) {
          w.failures = 1;
          ++failed_images;
          failure_log.push_back(setup.name() + " / " + n.klass + " / " + fams[f].slots[s].label +
                                ": " + std::to_string(bytes) + " bytes at " + where);
        }
        SweepFindings& rep = findings();
        std::lock_guard<std::mutex> lock(rep.mutex);
        if (std::find(rep.class_order.begin(), rep.class_order.end(), n.klass) ==
            rep.class_order.end())
          rep.class_order.push_back(n.klass);
        rep.add(rep.by_class, n.klass, setup.integrator(), kNeighbour, w);
        if (w.failures) rep.failing.insert("neighbour: " + n.klass + ": " + setup.name());
        rep.add(rep.by_setup, setup.name(), setup.integrator(), kNeighbour, w);
      }
    }

  // Monotonicity: a black dielectric's reflectance grows with ior (ior 0, the infinite mode,
  // last), at the centre and along the radius to the silhouette, in every family sweeping ior.
  const std::string mono_class = "monotone: black base colour, reflectance vs ior (centre to rim)";
  for (std::size_t f = 0; f < fams.size(); ++f) {
    const Axis& ax = *fams[f].axis;
    if (ax.name != "ior") continue;
    std::vector<std::size_t> order(ax.values.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    auto key = [&](std::size_t i) { return ax.values[i].v == 0 ? HUGE_VAL : ax.values[i].v; };
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
    for (std::size_t s = 0; s < fams[f].slots.size(); ++s) {
      if (fams[f].slots[s].job.material.base_color[0] != 0) continue;
      if (r.linear[f][s].size() != ax.values.size()) continue;
      const int size = setup.size, y = size / 2;
      Worst w;
      w.images = 1;
      const double tol = setup.monte_carlo() ? kTol.mc_monotone : kTol.split_monotone;
      for (std::size_t i = 1; i < order.size(); ++i) {
        const auto& prev = r.linear[f][s][order[i - 1]];
        const auto& next = r.linear[f][s][order[i]];
        if (prev.rgba.empty() || next.rgba.empty()) continue;
        for (int x = size / 2; x < size; ++x) {
          const float* a = &prev.rgba[(std::size_t(y) * size + x) * 4];
          const float* b = &next.rgba[(std::size_t(y) * size + x) * 4];
          if (a[3] <= 0 || b[3] <= 0) continue;
          const double va = a[0] / a[3], vb = b[0] / b[3];
          const double dev = (va - vb) / std::max({va, vb, 1e-30});  // relative decrease
          w.add(dev, tol,
                fams[f].slots[s].label + " ior " + ax.values[order[i - 1]].label + " -> " +
                    ax.values[order[i]].label + " at x " + std::to_string(x) + ": " +
                    fmt(va, "%.7g") + " -> " + fmt(vb, "%.7g"));
        }
      }
      if (w.ratio > 1) {
        w.failures = 1;
        ++failed_images;
        failure_log.push_back(setup.name() + " / " + mono_class + ": " + w.where);
      }
      SweepFindings& rep = findings();
      std::lock_guard<std::mutex> lock(rep.mutex);
      if (std::find(rep.class_order.begin(), rep.class_order.end(), mono_class) ==
          rep.class_order.end())
        rep.class_order.push_back(mono_class);
      rep.add(rep.by_class, mono_class, setup.integrator(), kMonotone, w);
      if (w.failures) rep.failing.insert("monotone: " + mono_class + ": " + setup.name());
      rep.add(rep.by_setup, setup.name(), setup.integrator(), kMonotone, w);
    }
  }

  for (const std::string& m : failure_log) ADD_FAILURE() << m;
  totals.images += images;
  totals.failures += failed_images;
  {
    std::lock_guard<std::mutex> lock(findings().mutex);
    findings().images += images;
  }
  std::printf("[sweep] %-34s %4ld images, %3ld failing, %.1f s (render %.1f s)\n",
              setup.name().c_str(), images, failed_images, seconds_since(t0), r.render_seconds);
  std::fflush(stdout);
}

// ---- The report, written once every sweep test has run ------------------------------------

class ReportWriter : public ::testing::Environment {
 public:
  void TearDown() override {
    const char* path = std::getenv("SWATCHD_SWEEP_REPORT");
    SweepFindings& r = findings();
    std::lock_guard<std::mutex> lock(r.mutex);
    if (!path || !*path || r.images == 0) return;
    std::vector<SweptAxis> swept;
    for (const Axis& a : axes()) {
      swept.push_back({a.name, {}});
      for (const Value& v : a.values) swept.back().labels.push_back(v.label);
    }
    write_stability_report(path, r, swept);
    std::printf("[sweep] report written to %s\n", path);
  }
};
[[maybe_unused]] ::testing::Environment* const kReportWriter =
    ::testing::AddGlobalTestEnvironment(new ReportWriter);

void run_presets(const std::vector<std::string>& presets, const std::string& test_name) {
  const auto t0 = Clock::now();
  SetupTotals totals;
  for (const Environment& env : environments())  // environment outermost: the prefilter cache
    for (const std::string& preset : presets)
      for (const api::Quality& q : variants(preset))
        for (api::Model model : {api::Model::Physical, api::Model::Gltf}) {
          RenderSetup s{preset, q, model, &env};
          if (s.monte_carlo()) s.size = kMonteCarloSize;
          run_setup(s, s.monte_carlo() ? Tier::MonteCarlo : Tier::Full, totals);
        }
  std::lock_guard<std::mutex> lock(findings().mutex);
  findings().seconds[test_name] = seconds_since(t0);
  EXPECT_EQ(totals.failures, 0) << totals.images << " images";
}

}  // namespace

// The split-sum presets (draft: preview with lighting=draft; preview), every case, plus sizes 16
// and 2048 once each.
TEST(StabilitySweep, SplitSumPresets) {
  run_presets({"draft", "preview"}, "split sum");
  const auto t0 = Clock::now();
  SetupTotals totals;
  for (int size : {16, 2048})
    for (api::Model model : {api::Model::Physical, api::Model::Gltf}) {
      RenderSetup s{"preview", *api::quality_preset("preview"), model, &environments()[0], size,
                    true};
      run_setup(s, Tier::Size, totals);
    }
  EXPECT_EQ(totals.failures, 0);
  std::lock_guard<std::mutex> lock(findings().mutex);
  findings().seconds["sizes 16, 2048"] = seconds_since(t0);
}

TEST(StabilitySweep, MonteCarloFinal) {
  run_presets({"final"}, "final");
}

TEST(StabilitySweep, MonteCarloReference) {
  run_presets({"reference"}, "reference");
}

}  // namespace swatchd::test
