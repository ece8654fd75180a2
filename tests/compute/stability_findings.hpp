// What the stability sweep (stability_sweep_test.cpp) finds, aggregated per input class, setup
// and pixel region, and the tolerances it holds every image to. The sweep fills findings();
// stability_report.hpp writes them as docs/stability.md.
#pragma once

#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

namespace swatchd::test::sweep {

inline std::string fmt(double v, const char* f = "%.3g") {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// ---- Tolerances (one place; the report prints them) -------------------------------------------

struct Tolerances {
  // Split sum, in albedo units (radiance / peak environment radiance).
  double split_identity =
      1e-4;  // model=physical, base colour 1 under white: exactly 1 (docs/rendering.md)
  double split_lut = 4e-3;  // anything read through the 65 x 65 lookup table (2048 samples
                            // per texel, bilinear): as tests/compute/physics_test.cpp
  // Monte Carlo at 32 samples per pixel: per pixel and for the mean over the covered pixels.
  double mc_pixel = 0.35;
  double mc_mean = 0.01;
  // Emissive radiance E is added in float: |error| <= E * eps_emissive (one rounding for the
  // split sum; Monte Carlo sums 32 samples in float: 32 roundings, n eps for a sum of n terms).
  double split_emissive = std::ldexp(1.0, -22);
  double mc_emissive = 32 * std::ldexp(1.0, -23);
  // Continuity: 8-bit sRGB display values (the renderer's own tone-mapped output).
  int neighbour_bytes = 1;
  // Monotonicity in ior: a decrease beyond this (relative to the larger value) is a failure.
  double split_monotone = 1e-6;  // float rounding: a few ulps of the multiple-scattering term
  double mc_monotone = 1e-3;     // measured 0: neighbours share random numbers (job index)
};
inline const Tolerances kTol;

// ---- Findings --------------------------------------------------------------------------------

// The worst (largest dev / tol) of one check over a group of images.
struct Worst {
  double dev = -1e300, tol = 1, ratio = -1e300;
  std::string where;
  long images = 0, failures = 0;
  // `w` is the location: a string, or a callable making one (only called for a new worst).
  template <class W>
  void add(double d, double t, W&& w) {
    const double r = t > 0 ? d / t : (d > 0 ? 1e300 : d);
    if (r > ratio) {
      ratio = r, dev = d, tol = t;
      if constexpr (std::is_invocable_v<W>)
        where = w();
      else
        where = w;
    }
  }
  void merge(const Worst& o) {
    if (o.ratio > ratio) ratio = o.ratio, dev = o.dev, tol = o.tol, where = o.where;
    images += o.images;
    failures += o.failures;
  }
  bool pass() const { return failures == 0; }
};

enum Check { kFinite, kBound, kReference, kMean, kNeighbour, kMonotone, kChecks };
inline constexpr const char* kCheckNames[kChecks] = {
    "finite, >= 0", "bound", "reference", "reference (image mean)", "neighbour", "monotone"};

// (row, integrator) -> the worst of each check. Rows: input classes ("ior = 1e30"), setups,
// pixel regions.
using Table = std::map<std::string, std::map<std::string, std::array<Worst, kChecks>>>;

struct SweepFindings {
  std::mutex mutex;
  // (row, integrator) -> per check. Rows: input classes ("ior = 1e30"), setups, regions.
  Table by_class, by_setup, by_region;
  std::vector<std::string> class_order;
  std::map<std::string, double> seconds;  // per TEST
  long images = 0, renders = 0;
  std::map<std::string, double> exempt;  // continuity pairs where the physics predicts a change

  std::set<std::string> failing;  // "check: input class: setup", every failure (no cap)
  void add(Table& table, const std::string& row, const std::string& integrator, Check c,
           const Worst& w) {
    table[row][integrator][c].merge(w);
  }
};
inline SweepFindings& findings() {
  static SweepFindings r;
  return r;
}

}  // namespace swatchd::test::sweep
