// Shared constants and data layouts of every swatchd kernel. The C++ mirrors of these structs are
// in compute/gpu_types.hpp; a static_assert there keeps the sizes equal.
#ifndef SWATCHD_COMMON_GLSL
#define SWATCHD_COMMON_GLSL

const float PI = 3.14159265358979323846;
const float TWO_PI = 6.28318530717958647692;
const float INV_PI = 0.31830988618379067154;

// Material flags (GpuMaterial.flags.x).
const uint MATERIAL_IOR_INFINITE = 1u;  // KHR_materials_ior ior = 0: Fresnel exactly 1
const uint MATERIAL_UNLIT = 2u;         // KHR_materials_unlit

struct GpuMaterial {
  vec4 base_color;     // linear rgb, alpha
  vec4 emissive;       // rgb = emissiveFactor * emissive_strength
  vec4 specular;       // rgb = specularColorFactor, a = specularFactor
  vec4 params;         // x metallic, y roughness, z f0 of the IOR (exact, from double), w 1/ior (0: infinite)
  uvec4 flags;         // x MATERIAL_* bits; y..w reserved
  vec4 transmission;   // x transmission factor, y thickness (0: thin-walled), z dispersion, w ior (0: infinite)
  vec4 attenuation;    // rgb extinction coefficient sigma = -ln(attenuationColor) / attenuationDistance (finite)
  vec4 clearcoat;      // x factor, y roughness
  vec4 iridescence;    // x factor, y film ior, z thickness min, w thickness max (nm)
  vec4 sheen;          // rgb colour, a roughness
  vec4 anisotropy;     // x strength, y cos(rotation), z sin(rotation) (KHR_materials_anisotropy)
  vec4 reserved;
};

// Where each prefiltered level of the environment sits in the texel buffer.
// spec[i] = (first texel, width, height, 0), roughness of level i = i / (spec_count - 1).
struct EnvLayout {
  ivec4 spec[8];
  ivec4 irradiance;    // (first texel, width, height, 0): cosine-convolved radiance (E / pi)
  ivec4 counts;        // x = number of specular levels, y = number of mip levels
  ivec4 cdf;           // importance sampling of level 0: (marginal first, conditional first, w, h)
  vec4 sh[9];          // irradiance / pi as 9 real spherical harmonics (rgb), for the draft rung
  ivec4 mip[12];       // box-filtered pyramid of level 0 (mip[0] = spec[0]), counts.y levels
};

// NaN- and Inf-safe clamp to [0, hi]: NaN -> 0 (comparisons with NaN are false).
float safe_clamp(float x, float hi) { return x > 0.0 ? min(x, hi) : 0.0; }

float max3(vec3 v) { return max(v.x, max(v.y, v.z)); }

#endif
