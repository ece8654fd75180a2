// Closed-form integrals over the texels of an equirect mip chain: solid angles, and the
// radiance-weighted direction moments the irradiance level and the texel quadrature read.
#pragma once

#include <vector>

#include "compute/environment.hpp"

namespace swatchd::compute {

// Solid angle of texel row y of an equirect map of height h, per texel of a w-wide row.
double row_solid_angle(int y, int w, int h);

// For each texel of chain level `source`, what prefilter.comp's irradiance (mode 1) sums: per
// colour channel the radiance-weighted vector solid angle of the level-0 texels inside it, and
// the plain one, as three texels (V_r, A.x), (V_g, A.y), (V_b, A.z) (details in the .cpp).
std::vector<float> irradiance_moments(const MipChain& chain, int source);

// For each level of the chain, per texel (c, Omega): the radiance-weighted centroid direction
// and the solid angle, what the texel quadrature (quadrature.glsl) sums over.
std::vector<std::vector<float>> mip_centroids(const MipChain& chain);

}  // namespace swatchd::compute
