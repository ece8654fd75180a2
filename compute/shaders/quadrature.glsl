// The texel quadrature, swatch_mc.comp's deterministic integrator of opaque materials (included
// there after eval_bsdf and luminance, which it calls). Deterministic and noise-free (quality.quadrature_tolerance > 0; pc.filtered < 0, the tolerance
// in pc.lod_bias): per camera ray the BSDF is summed over the environment's texels,
// f(v, c) L Omega cos per texel, c the texel's radiance-weighted centroid and Omega its solid
// angle (compute/texel_moments.cpp, mip_centroids), at the pixel's own view: no v = n assumption,
// no prefiltered level, no irradiance level. The texels form a tree of three levels of the box
// pyramid, each four times finer than the last: the coarse level (32 x 16) everywhere, a texel
// replaced by its 4 x 4 children wherever its midpoint error, estimated from the lobe's width and
// the texel's distance from the mirror direction (quad_refine), would exceed the tolerance, or
// where it reaches the core. The core of a narrow lobe (finest texels within Q_CORE texels of the
// mirror direction, fading to none for a lobe four finest texels wide) is not summed: its share of the lobe's albedo is what the table's A
// and B leave after the rest of the sum (so the lobe's mass is exact whatever the quadrature's
// error), lit by Q_SUB x Q_SUB sub-rays over the ray's share of the pixel, each reading the
// box-filtered map along its own mirror direction over its spacing (the footprint of a smooth
// lobe, which dominates its error, integrated as a box). The multiple-scattering and gltf
// residual lobes (eval_bsdf without the GGX lobe) and the diffuse base are summed at the same
// leaves. Plain Schlick Fresnel only (no iridescence: monte_carlo.cpp keeps Monte Carlo for it).
// Measured in docs/quality.md, "The texel quadrature".
#ifndef SWATCHD_QUADRATURE_GLSL
#define SWATCHD_QUADRATURE_GLSL

const float Q_CORE = 2.0;      // the core's radius, in finest texels
const int Q_SUB = 8;           // sub-rays per side of a ray's share of the pixel, for the core
const float Q_SPACING = 1.0;   // a sub-ray reads over (Q_SPACING x its spacing)^2 more solid angle
// Camera rays per pixel side: Q_RAY_K x how much faster than at the image's centre the pixel's
// reflections turn radially (toward the silhouette), up to sqrt(quadrature_rays).
const float Q_RAY_K = 0.6;

// The ray being shaded, in the map's frame (set by shade_quadrature), and its sums.
vec3 q_n, q_v, q_v_tangent, q_peak, q_tx, q_ty;
float q_mu_v;  // q_v_tangent.z, at least 1e-4
ViewTerms q_t;
GpuMaterial q_m;
float q_base_scale, q_alpha, q_width, q_tolerance, q_core;
vec3 q_sa, q_sb, q_rest, q_diffuse;  // sum f L Omega: the GGX lobe's (1 - s) and s parts, the other lobes
float q_ua, q_ub;         // the same with L = 1 (the summed part's albedo)

// One leaf of the tree: a texel of direction `dir`, mean radiance and solid angle; a core texel
// adds to the other lobes and the diffuse base only.
void quad_leaf(vec3 dir, vec3 radiance, float omega, bool core) {
  vec3 l = vec3(dot(dir, q_tx), dot(dir, q_ty), dot(dir, q_n));
  if (l.z <= 0.0) return;
  vec3 v = q_v_tangent;
  vec3 h = normalize(v + l);
  vec3 phi = radiance * omega;
  q_diffuse += (l.z * INV_PI) * phi;
  if (!core) {
    float dv = float(ggx_dv(q_mu_v, l.z, h.z, q_alpha)) * l.z;
    float s = float(schlick_w(clamp(dot(v, h), 0.0, 1.0)));
    q_sa += (dv * (1.0 - s)) * phi;
    q_sb += (dv * s) * phi;
    q_ua += dv * (1.0 - s) * omega;
    q_ub += dv * s * omega;
  }
  q_rest += vec3(eval_bsdf(q_t, q_m, v, l, true, q_base_scale)) * (l.z) * phi;
}

// Angle of a direction from the mirror direction (the chord: never more than the angle).
float quad_angle(vec3 dir) { return sqrt(max(2.0 - 2.0 * dot(dir, q_peak), 0.0)); }

// Whether a texel `h` radians tall whose centroid is `theta` from the mirror direction is
// refined: its nearest point is within reach of the core, or its midpoint error, (h / s)^2 / 6
// relative to the lobe around it (s: the larger of the lobe's width and the distance) times
// the share of the lobe that far out ((width / theta)^2 beyond the width), exceeds the tolerance
// (weighting it by the texel's radiance over the map's mean changed no panel error by 0.05).
bool quad_refine(float theta, float h) {
  float t = max(theta - 0.75 * h, 0.0);
  if (t < q_core) return true;
  float s = max(t, q_width);
  float e = h * h / (6.0 * s * s);
  if (t > q_width) e *= (q_width * q_width) / (t * t);
  return e > q_tolerance;
}

// Texel `i` of pyramid level `level` (its radiance at .x, its centroid and solid angle at .w),
// `h` radians tall: true if it is to be refined, else summed as a leaf.
bool quad_refined_else_leaf(ivec4 level, int i, float h) {
  vec4 c = texelFetch(env_texels, level.w + i);
  if (quad_refine(quad_angle(c.xyz), h)) return true;
  quad_leaf(c.xyz, texelFetch(env_texels, level.x + i).rgb, c.w, false);
  return false;
}

// The camera ray through image point `at` (pixels) hitting the sphere at p, which stands for a
// square of `share` pixels a side (its sub-rays cover it).
real3 shade_quadrature(GpuMaterial material, vec3 p, vec3 v_world, uint job, float footprint, vec2 at,
                       float share) {
  Surface sf = surface_at(material, job, p, v_world, footprint);
  GpuMaterial m = sf.m;
  vec3 n = sf.n;
  if ((m.flags.x & MATERIAL_UNLIT) != 0u) return real3(m.base_color.rgb);
  float mu_v = clamp(dot(n, v_world), 1e-4, 1.0);
  ViewTerms t = view_terms(m, mu_v);
  float base_scale = 1.0;
#if defined(FEATURE_SHEEN)
  base_scale = 1.0 - max3(m.sheen.rgb) * sheen_albedo(mu_v, sheen_roughness_clamped(m.sheen.a));
#endif
  vec3 diffuse_albedo = (1.0 - t.metallic) * t.diffuse_weight * base_scale * t.base;

  q_n = env_frame(n);
  q_v = env_frame(v_world);
  q_peak = reflect(-q_v, q_n);
  orthonormal_basis(q_n, q_tx, q_ty);
  q_v_tangent = vec3(dot(q_v, q_tx), dot(q_v, q_ty), dot(q_v, q_n));
  q_mu_v = max(q_v_tangent.z, 1e-4);
  q_t = t;
  q_m = m;
  q_base_scale = base_scale;
  q_alpha = max(t.alpha, MIRROR_ALPHA);
  q_tolerance = pc.lod_bias;
  q_sa = q_sb = q_rest = q_diffuse = vec3(0.0);
  q_ua = q_ub = 0.0;

  // The coarse level: the first no wider than 32 (level 0 for a map that small; every level
  // has its centroids).
  int kc = 0;
  while (kc + 1 < env_layout.counts.y && env_layout.mip[kc].y > 32) ++kc;
  int km = max(kc - 2, 0), kf = max(kc - 4, 0);
  ivec4 lc = env_layout.mip[kc], lm = env_layout.mip[km], lf = env_layout.mip[kf];
  float hc = PI / float(lc.z), hm = PI / float(lm.z), hf = PI / float(lf.z);
  q_width = 2.0 * q_alpha;
  // A lobe several finest texels wide is summed whole (no core): D at the centroids is exact
  // enough there, and a core that wide would be lit by a box-filtered read.
  q_core = Q_CORE * hf * clamp((4.0 * hf - q_width) / (3.0 * hf), 0.0, 1.0);
  int rxm = lm.y / lc.y, rym = lm.z / lc.z, rxf = lf.y / lm.y, ryf = lf.z / lm.z;
  for (int y = 0; y < lc.z; ++y) {
    for (int x = 0; x < lc.y; ++x) {
      if (!quad_refined_else_leaf(lc, y * lc.y + x, hc)) continue;
      for (int j = 0; j < rym; ++j) {
        for (int ii = 0; ii < rxm; ++ii) {
          int mx = x * rxm + ii, my = y * rym + j;
          if (!quad_refined_else_leaf(lm, my * lm.y + mx, hm)) continue;
          for (int jf = 0; jf < ryf; ++jf) {
            for (int iff = 0; iff < rxf; ++iff) {
              int fi = (my * ryf + jf) * lf.y + mx * rxf + iff;
              vec4 cf = texelFetch(env_texels, lf.w + fi);
              quad_leaf(cf.xyz, texelFetch(env_texels, lf.x + fi).rgb, cf.w, quad_angle(cf.xyz) < q_core);
            }
          }
        }
      }
    }
  }
  vec3 f0e = mix(t.weight * t.f0, t.base, t.metallic) * base_scale;
  float f90e = mix(t.weight, 1.0, t.metallic) * base_scale;
  // The core: what the lobe's albedo leaves after the rest of the sum, lit by Q_SUB x Q_SUB
  // sub-rays over the ray's share of the pixel, each reading the box-filtered map along its own
  // mirror direction and weighted by its own albedo.
  float lum_all = luminance(f0e * t.lut.x + f90e * t.lut.y);
  float lum_tail = luminance(f0e * q_ua + f90e * q_ub);
  float core_share = lum_all > 0.0 ? clamp(1.0 - lum_tail / lum_all, 0.0, 1.0) : 0.0;
  vec3 core = vec3(0.0);
  float hits = 0.0;
  // Each sub-ray reads over the lobe's half-mass disc (at most the core) and its spacing in
  // reflected angle.
  float spacing = pixel_reflection_width(p, v_world, footprint) * share / float(Q_SUB);
  float omega_core = min(PI * 4.0 * q_alpha * q_alpha, PI * q_core * q_core) + Q_SPACING * spacing * spacing;
  vec3 n_shift = sf.n - normalize(p);
  for (int j = 0; j < Q_SUB; ++j) {
    for (int i = 0; i < Q_SUB; ++i) {
      vec2 off = (vec2(i, j) + 0.5) / float(Q_SUB) - 0.5;
      vec3 d = camera_ray(at + off * share, float(pc.size));
      vec3 ps;
      if (!hit_unit_sphere(CAMERA_POS, d, ps)) continue;
      vec3 ns = normalize(normalize(ps) + n_shift);
      float mu = clamp(dot(ns, -d), 1e-4, 1.0);
      vec4 lut = lut_lookup(mu, t.roughness);
      vec2 uv = env_uv(reflect(d, ns));
      core += (f0e * lut.x + f90e * lut.y) * env_box_uv(uv, env_box_lod(uv, omega_core, 0.0));
      hits += 1.0;
    }
  }
  if (hits > 0.0) core *= core_share / hits;
  vec3 result = f0e * q_sa + f90e * q_sb + core + q_rest + diffuse_albedo * q_diffuse;
  return real3(result * sf.occlusion + m.emissive.rgb);
}

#endif
