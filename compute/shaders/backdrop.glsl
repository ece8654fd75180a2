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

// Seen by a ray leaving the sphere (through it, after refraction): the backdrop plane where the
// ray reaches it, the environment everywhere else (and always, for matte and environment).
vec3 scene_radiance_for(int background, vec3 o, vec3 d) {
  bool plane = (background == BACKGROUND_CHECKER || background == BACKGROUND_PATTERN) && d.z < -1e-6;
  if (!plane) return env_radiance(d);
  return background == BACKGROUND_CHECKER ? checker_backdrop(o, d, 0.0) : pattern_backdrop(o, d, 0.0);
}

#endif
