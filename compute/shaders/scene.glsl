// The fixed swatch scene: a unit sphere at the origin, a perspective camera on +Z at distance 4
// looking at the origin, +Y up, vertical field of view 30 degrees, square image. Pixel (0, 0) is
// the top-left corner. The checker backdrop is the plane z = -3 behind the sphere.
#ifndef SWATCHD_SCENE_GLSL
#define SWATCHD_SCENE_GLSL
#include "common.glsl"

const vec3 CAMERA_POS = vec3(0.0, 0.0, 4.0);
const float TAN_HALF_FOV = 0.26794919243112270;     // tan(15 degrees)
const float TAN_SILHOUETTE = 0.25819888974716113;   // tan(asin(1/4)): the sphere's angular radius
const float CHECKER_Z = -3.0;
const float CHECKER_SQUARE = 0.5;                   // world units per square
const vec3 CHECKER_DARK = vec3(0.18);
const vec3 CHECKER_LIGHT = vec3(0.42);

// Ray through a point of the image plane given in pixels (continuous, 0..size).
vec3 camera_ray(vec2 pixel, float size) {
  vec2 ndc = vec2(2.0 * pixel.x / size - 1.0, 1.0 - 2.0 * pixel.y / size);
  return normalize(vec3(ndc * TAN_HALF_FOV, -1.0));
}

// Nearest intersection with the unit sphere; false on a miss (or a graze: disc <= 0).
bool hit_unit_sphere(vec3 o, vec3 d, out vec3 p) {
  float b = dot(o, d);
  float c = dot(o, o) - 1.0;
  float disc = b * b - c;
  if (disc <= 0.0) return false;
  float t = -b - sqrt(disc);
  p = o + t * d;
  return t > 0.0;
}

// How far the reflected direction turns across one pixel of the sphere (radians), for a point
// whose geometric normal makes cos(theta) = mu with the view, `spread` being the pixel's width in
// ray angle: a convex mirror, so it grows to the silhouette. In the plane of the camera, the
// centre and the point, a ray at angle alpha from the axis meets the sphere at sin(theta) =
// D sin(alpha) (D = |CAMERA_POS|) and reflects at 2 theta - alpha: radially the reflection turns
// (2 D cos(alpha) / cos(theta) - 1) times the ray's step; tangentially (a turn about the axis)
// (2 D cos(theta) cos(alpha) - cos(2 theta)) times. Returned: the geometric mean of the two
// (the width of a square of the footprint's solid angle).
float reflection_spread(float mu, float spread) {
  const float D = CAMERA_POS.z;
  float sin2 = max(1.0 - mu * mu, 0.0);
  float cos_alpha = sqrt(max(1.0 - sin2 / (D * D), 0.0));
  float radial = 2.0 * D * cos_alpha / max(mu, 1e-4) - 1.0;
  float tangential = 2.0 * D * mu * cos_alpha - (2.0 * mu * mu - 1.0);
  return spread * sqrt(max(radial * tangential, 0.0));
}
// The same at the sphere's point p seen along v, `footprint` being the pixel's width in world
// units at p (spread x distance, as swatch.comp's main passes it to shade()).
float pixel_reflection_width(vec3 p, vec3 v, float footprint) {
  return reflection_spread(dot(normalize(p), v), footprint / length(p - CAMERA_POS));
}

// Box-filtered checkerboard (analytic integral of the square wave over the footprint w). Below
// a footprint of 1e-3 squares the difference of two fract()s of ~1e1 cancels to float noise,
// so a point sample is taken instead (the rays leaving a refracting ball have no footprint).
float filtered_checker(vec2 p, vec2 w) {
  if (max(w.x, w.y) < 1e-3) {
    vec2 c = floor(p);
    return mod(c.x + c.y, 2.0) != 0.0 ? 1.0 : 0.0;
  }
  vec2 i = 2.0 * (abs(fract((p - 0.5 * w) * 0.5) - 0.5) - abs(fract((p + 0.5 * w) * 0.5) - 0.5)) / w;
  return 0.5 - 0.5 * i.x * i.y;
}

// Where a ray meets the backdrop plane, in squares, with its footprint there (`spread` is the
// ray footprint per unit distance); false for rays that never reach it.
bool backdrop_hit(vec3 o, vec3 d, float spread, out vec3 hit, out float w) {
  hit = vec3(0.0);
  w = 0.0;
  if (d.z >= -1e-6) return false;
  float t = (CHECKER_Z - o.z) / d.z;
  hit = o + t * d;
  w = spread * t / CHECKER_SQUARE;
  return true;
}

// The checker backdrop's radiance along a ray; rays that never reach the plane see the dark tone.
vec3 checker_backdrop(vec3 o, vec3 d, float spread) {
  vec3 hit;
  float w;
  if (!backdrop_hit(o, d, spread, hit, w)) return CHECKER_DARK;
  return mix(CHECKER_DARK, CHECKER_LIGHT, filtered_checker(hit.xy / CHECKER_SQUARE, vec2(w)));
}

// The `pattern` backdrop: the checker's squares tinted by quadrant of the plane (red top-left,
// green top-right, blue bottom-left, yellow bottom-right, as seen from the camera), so that an
// inverted or mirrored image through a refracting ball is obvious.
vec3 pattern_backdrop(vec3 o, vec3 d, float spread) {
  vec3 hit;
  float w;
  if (!backdrop_hit(o, d, spread, hit, w)) return CHECKER_DARK;
  vec3 tint = hit.y >= 0.0 ? (hit.x < 0.0 ? vec3(0.80, 0.10, 0.08) : vec3(0.10, 0.60, 0.12))
                           : (hit.x < 0.0 ? vec3(0.08, 0.16, 0.80) : vec3(0.85, 0.72, 0.08));
  return mix(vec3(0.02), tint, filtered_checker(hit.xy / CHECKER_SQUARE, vec2(w)));
}

#endif
