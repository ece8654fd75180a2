// What is behind and around the sphere. Included after environment.glsl; the kernel's push
// constants carry `background` (one of the codes below, set by compute/vulkan_renderer.cpp).
#ifndef SWATCHD_BACKDROP_GLSL
#define SWATCHD_BACKDROP_GLSL
#include "scene.glsl"

const int BACKGROUND_CHECKER = 0;
const int BACKGROUND_ENVIRONMENT = 1;
const int BACKGROUND_MATTE = 2;    // transparent or a colour: composited after tone mapping
const int BACKGROUND_PATTERN = 3;

// Seen by a camera ray that misses the sphere (0 for a matte: the tone-map pass fills it).
vec3 backdrop(int background, vec3 o, vec3 d, float spread) {
  if (background == BACKGROUND_CHECKER) return checker_backdrop(o, d, spread);
  if (background == BACKGROUND_PATTERN) return pattern_backdrop(o, d, spread);
  if (background == BACKGROUND_ENVIRONMENT) return env_radiance(d);
  return vec3(0.0);
}

// Whether a ray leaving the sphere along d sees the backdrop plane (checker and pattern only).
bool sees_backdrop_plane(int background, vec3 d) {
  return (background == BACKGROUND_CHECKER || background == BACKGROUND_PATTERN) && d.z < -1e-6;
}

// Seen by a ray leaving the sphere (through it, after refraction): the backdrop plane where the
// ray reaches it, the environment everywhere else (and always, for matte and environment).
vec3 scene_radiance_for(int background, vec3 o, vec3 d) {
  return sees_backdrop_plane(background, d) ? backdrop(background, o, d, 0.0) : env_radiance(d);
}

// The same over a lobe about d as wide as a GGX reflection lobe of `roughness` (a rough exit):
// the prefiltered environment, or the plane filtered over the lobe's full width at half maximum.
vec3 scene_lobe_radiance_for(int background, vec3 o, vec3 d, float roughness) {
  return sees_backdrop_plane(background, d) ? backdrop(background, o, d, 2.6 * roughness * roughness)
                                            : env_specular(d, d, roughness, 0.0);
}

#endif
