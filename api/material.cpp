#include "api/material.hpp"

#include <cmath>

namespace swatchd::api {

double dielectric_f0(double ior) {
  if (ior == kInfiniteIorMode) return 1.0;  // the mode flag: Fresnel is exactly 1
  const double r = (ior - 1.0) / (ior + 1.0);
  return r * r;
}

bool is_valid_ior(double ior) {
  return ior == kInfiniteIorMode || (std::isfinite(ior) && ior >= 1.0);
}

}  // namespace swatchd::api
