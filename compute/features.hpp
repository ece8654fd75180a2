// A material's feature set: which optional parts of the swatch kernels it needs. Each set selects
// a shader variant compiled with exactly those defines (a plain material compiles none of the
// transmission, coat, sheen, film or texture code); the renderer groups a batch's swatches by it.
#pragma once

#include <string>

#include "compute/renderer.hpp"
#include "compute/vulkan_device.hpp"

namespace swatchd::compute {

// The feature defines of one job: FEATURE_TRANSMISSION, FEATURE_VOLUME, FEATURE_DISPERSION,
// FEATURE_CLEARCOAT, FEATURE_SHEEN, FEATURE_IRIDESCENCE, FEATURE_ANISOTROPY (strength > 0),
// TEXTURES (any texture) and
// TEXTURE_<SLOT> for each bound slot whose feature is on (TEXTURE_BASE_COLOR, ...). A feature is
// on only where it can change the image: transmission needs a factor > 0 (textures multiply it), a
// dielectric part (metallic < 1 or a metallic texture) and a finite IOR (ior = 0 reflects
// everything); volume needs transmission and thicknessFactor > 0 (else thin-walled); dispersion
// needs a volume; unlit materials need nothing but their base colour texture.
Defines feature_defines(const SwatchJob& job);

// Every feature and texture define at once: the kernel a renderer without variants would run.
Defines all_feature_defines();

// "FEATURE_CLEARCOAT,TEXTURE_NORMAL" (sorted, comma-separated; "" for a plain material): the
// grouping key of a batch and the `variant` a manifest reports.
std::string feature_key(const Defines& features);

}  // namespace swatchd::compute
