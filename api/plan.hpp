// From an asset and options to the list of swatches a request renders: rows = selected
// materials in request order, columns = IOR values in request order.
#pragma once

#include <vector>

#include "api/error.hpp"
#include "api/gltf_upload.hpp"
#include "api/options.hpp"

namespace swatchd::api {

struct SwatchSpec {
  int row = 0, column = 0;
  int material = 0;          // index into Asset::materials
  double ior = kDefaultIor;  // resolved (0 = infinite-IOR mode)
  double f0 = 0.04;          // dielectric_f0(ior), before KHR_materials_specular
  Warnings warnings;         // the material's warnings plus any about this IOR choice
};

struct SwatchPlan {
  int rows = 0, columns = 0;
  std::vector<SwatchSpec> swatches;  // row-major
};

Expected<SwatchPlan> plan_swatches(const Asset& asset, const SwatchOptions& options,
                                   const Limits& limits);

}  // namespace swatchd::api
