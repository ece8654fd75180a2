// The sheen lobe's directional albedo table (Charlie D, Ashikhmin V, no Fresnel), which layers.glsl
// reads to scale the base under a sheen. It depends on nothing but its own definition, so it is
// computed at build time (compute/generators/sheen_albedo.cpp): at run time it would cost about
// 0.3 s of one core in every worker's first request with a sheen material.
#pragma once

namespace swatchd::compute {

inline constexpr int kSheenLutSize = 32;  // N.V x sheen roughness in [0.07, 1]

// Row j: sheen roughness 0.07 + 0.93 j / 31; column i: N.V = i / 31 (at least 1e-4).
extern const float kSheenAlbedo[kSheenLutSize * kSheenLutSize];

}  // namespace swatchd::compute
