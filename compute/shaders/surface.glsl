// The material at one point of the sphere: the factors of GpuMaterial times the textures the
// variant samples (TEXTURE_<SLOT> defines; compute/features.cpp), per glTF: baseColor rgba,
// metallicRoughness (g roughness, b metallic), normal (tangent space, scaled), occlusion (r,
// strength), emissive rgb, specular (a) and specularColor (rgb), transmission (r), thickness (g),
// clearcoat (r), clearcoatRoughness (g), clearcoatNormal, iridescence (r), iridescenceThickness
// (g: mix(min, max, g)), sheenColor (rgb), sheenRoughness (a).
//
// Every TEXCOORD_n set is the sphere's own UV (textures.glsl: u = longitude with u = 0.5 facing
// the camera, v = colatitude from the north pole): a swatch has no mesh, so each texture wraps
// the sphere once, through its KHR_texture_transform.
//
// Included after textures.glsl (and its buffers) and common.glsl.
#ifndef SWATCHD_SURFACE_GLSL
#define SWATCHD_SURFACE_GLSL

struct Surface {
  GpuMaterial m;      // factors with the textures applied
  vec3 n;             // shading normal (normal map), unit
  vec3 coat_n;        // the clear coat's normal (its own normal map, else the geometry's)
  float occlusion;    // ambient occlusion of the environment light (1 = none)
#if defined(FEATURE_ANISOTROPY)
  vec3 aniso_t;       // the anisotropy direction: unit, tangent to n
  float aniso;        // its strength in [0, 1] (0: the isotropic lobe)
#endif
};

#if defined(FEATURE_ANISOTROPY)
// KHR_materials_anisotropy: the direction (the texture's rg in [-1, 1], else the tangent (1, 0)),
// turned counter-clockwise by anisotropyRotation in the sphere's (t, b) frame at the geometric
// normal `ng`, then made tangent to the shading normal `n` (Gram-Schmidt). Not turned with
// KHR_texture_transform, like normal maps. A direction that vanishes gives strength 0.
void anisotropy_at(inout Surface s, vec3 ng, vec2 dir, float strength) {
  float c = s.m.anisotropy.y, sn = s.m.anisotropy.z;
  vec2 d = vec2(c * dir.x - sn * dir.y, sn * dir.x + c * dir.y);
  vec3 t, b;
  sphere_tangent_frame(ng, t, b);
  vec3 w = t * d.x + b * d.y;
  w -= s.n * dot(s.n, w);
  float l = length(w);
  s.aniso_t = l > 1e-6 ? w / l : t;
  s.aniso = l > 1e-6 ? clamp(strength, 0.0, 1.0) : 0.0;
}
#endif

// `world_footprint`: the pixel's width in world units at the point (mip selection).
Surface surface_at(GpuMaterial m, uint job, vec3 n, vec3 v, float world_footprint) {
  Surface s;
  s.m = m;
  s.n = n;
  s.coat_n = n;
  s.occlusion = 1.0;
#if defined(TEXTURES)
  vec2 uv = sphere_uv(n);
  float fp = sphere_uv_footprint(n, v, world_footprint);
#if defined(TEXTURE_BASE_COLOR)
  s.m.base_color *= sample_slot(job, TEXTURE_SLOT_BASE_COLOR, uv, fp);
#endif
#if defined(TEXTURE_METALLIC_ROUGHNESS)
  vec4 mr = sample_slot(job, TEXTURE_SLOT_METALLIC_ROUGHNESS, uv, fp);
  s.m.params.x *= mr.b;
  s.m.params.y *= mr.g;
#endif
#if defined(TEXTURE_NORMAL)
  s.n = sample_normal_slot(job, TEXTURE_SLOT_NORMAL, n, uv, fp);
#endif
#if defined(TEXTURE_OCCLUSION)
  s.occlusion = 1.0 + slot_scale(job, TEXTURE_SLOT_OCCLUSION) *
                          (sample_slot(job, TEXTURE_SLOT_OCCLUSION, uv, fp).r - 1.0);
#endif
#if defined(TEXTURE_EMISSIVE)
  s.m.emissive.rgb *= sample_slot(job, TEXTURE_SLOT_EMISSIVE, uv, fp).rgb;
#endif
#if defined(TEXTURE_SPECULAR)
  s.m.specular.a *= sample_slot(job, TEXTURE_SLOT_SPECULAR, uv, fp).a;
#endif
#if defined(TEXTURE_SPECULAR_COLOR)
  s.m.specular.rgb *= sample_slot(job, TEXTURE_SLOT_SPECULAR_COLOR, uv, fp).rgb;
#endif
#if defined(TEXTURE_TRANSMISSION)
  s.m.transmission.x *= sample_slot(job, TEXTURE_SLOT_TRANSMISSION, uv, fp).r;
#endif
#if defined(TEXTURE_THICKNESS)
  s.m.transmission.y *= sample_slot(job, TEXTURE_SLOT_THICKNESS, uv, fp).g;
#endif
#if defined(TEXTURE_CLEARCOAT)
  s.m.clearcoat.x *= sample_slot(job, TEXTURE_SLOT_CLEARCOAT, uv, fp).r;
#endif
#if defined(TEXTURE_CLEARCOAT_ROUGHNESS)
  s.m.clearcoat.y *= sample_slot(job, TEXTURE_SLOT_CLEARCOAT_ROUGHNESS, uv, fp).g;
#endif
#if defined(TEXTURE_CLEARCOAT_NORMAL)
  s.coat_n = sample_normal_slot(job, TEXTURE_SLOT_CLEARCOAT_NORMAL, n, uv, fp);
#endif
#if defined(TEXTURE_IRIDESCENCE)
  s.m.iridescence.x *= sample_slot(job, TEXTURE_SLOT_IRIDESCENCE, uv, fp).r;
#endif
#if defined(TEXTURE_IRIDESCENCE_THICKNESS)
  s.m.iridescence.w = mix(m.iridescence.z, m.iridescence.w,
                          sample_slot(job, TEXTURE_SLOT_IRIDESCENCE_THICKNESS, uv, fp).g);
#endif
#if defined(TEXTURE_SHEEN_COLOR)
  s.m.sheen.rgb *= sample_slot(job, TEXTURE_SLOT_SHEEN_COLOR, uv, fp).rgb;
#endif
#if defined(TEXTURE_SHEEN_ROUGHNESS)
  s.m.sheen.a *= sample_slot(job, TEXTURE_SLOT_SHEEN_ROUGHNESS, uv, fp).a;
#endif
#endif
#if defined(FEATURE_ANISOTROPY)
  vec2 aniso_dir = vec2(1.0, 0.0);
  float aniso_strength = s.m.anisotropy.x;
#if defined(TEXTURE_ANISOTROPY)
  vec3 at = sample_slot(job, TEXTURE_SLOT_ANISOTROPY, uv, fp).rgb;
  aniso_dir = at.rg * 2.0 - 1.0;
  aniso_strength *= at.b;
#endif
  anisotropy_at(s, n, aniso_dir, aniso_strength);
#endif
  return s;
}

#endif
