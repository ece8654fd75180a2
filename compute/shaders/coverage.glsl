// Analytic silhouette coverage of one pixel (aa 1): the silhouette is locally a straight edge
// across the pixel, so a box filter covers box_under_edge of it. The pixel is shaded
// once at the centroid of the covered part and once at the centroid of the uncovered part (two
// evaluations at most). swatch.comp shades these points; env_table.comp looks up the
// environment at the covered one.
#ifndef SWATCHD_COVERAGE_GLSL
#define SWATCHD_COVERAGE_GLSL
#include "scene.glsl"

struct Coverage {
  float covered;     // fraction of the pixel the sphere covers
  float dist;        // from the image centre to the pixel centre, in pixels
  float silhouette;  // the sphere's radius in the image, in pixels
  vec2 radial;       // unit, from the image centre through the pixel centre (0 at the centre)
  vec2 half_size;    // the image centre
};

// The share of a unit pixel on the inner side of a straight edge whose normal is `n` (unit), at
// signed distance `s` from the pixel's centre (s > 0: the centre is inside): 1/2 + s / a along
// the edge's middle, a corner's triangle u^2 / (2 a b) near either end (a >= b the normal's
// components' sizes). A diagonal edge's pixel is up to 0.71 wide across it, not 1.
float box_under_edge(vec2 n, float s) {
  float a = max(abs(n.x), abs(n.y)), b = min(abs(n.x), abs(n.y));
  float half_extent = 0.5 * (a + b);
  if (s >= half_extent) return 1.0;
  if (s <= -half_extent) return 0.0;
  if (abs(s) <= 0.5 * (a - b)) return 0.5 + s / a;
  float u = half_extent - abs(s);
  float corner = u * u / (2.0 * a * b);
  return s > 0.0 ? 1.0 - corner : corner;
}

Coverage pixel_coverage(uvec2 id, float fsize) {
  Coverage c;
  c.silhouette = 0.5 * fsize * TAN_SILHOUETTE / TAN_HALF_FOV;
  c.half_size = vec2(0.5 * fsize);
  vec2 centre = vec2(id) + 0.5;
  c.dist = length(centre - c.half_size);
  c.radial = c.dist > 0.0 ? (centre - c.half_size) / c.dist : vec2(1.0, 0.0);
  c.covered = box_under_edge(c.radial, c.silhouette - c.dist);
  return c;
}

// The camera ray through the centroid of the covered part (for covered > 0).
vec3 covered_ray(Coverage c, float fsize) {
  float r_in = c.covered >= 1.0 ? c.dist : min(0.5 * (c.dist - 0.5 + c.silhouette), c.silhouette - 0.01);
  return camera_ray(c.half_size + c.radial * r_in, fsize);
}

// The camera ray through the centroid of the uncovered part, for `covered` < 1 (c.covered, or 0
// where the covered ray grazed the sphere).
vec3 uncovered_ray(Coverage c, float covered, float fsize) {
  float r_out = covered <= 0.0 ? c.dist : 0.5 * (c.silhouette + c.dist + 0.5);
  return camera_ray(c.half_size + c.radial * r_out, fsize);
}

#endif
