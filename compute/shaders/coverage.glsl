// Analytic silhouette coverage of one pixel (aa 1): the silhouette is locally a straight edge
// across the pixel, so a box filter covers clamp(R - d + 1/2, 0, 1) of it. The pixel is shaded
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

Coverage pixel_coverage(uvec2 id, float fsize) {
  Coverage c;
  c.silhouette = 0.5 * fsize * TAN_SILHOUETTE / TAN_HALF_FOV;
  c.half_size = vec2(0.5 * fsize);
  vec2 centre = vec2(id) + 0.5;
  c.dist = length(centre - c.half_size);
  c.covered = clamp(c.silhouette - c.dist + 0.5, 0.0, 1.0);
  c.radial = c.dist > 0.0 ? (centre - c.half_size) / c.dist : vec2(0.0);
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
