// One job's GpuMaterial (common.glsl) from the uniform texel buffer `material_texels`, which the
// including kernel declares at BINDING_MATERIALS: the struct's 12 vec4s in order, fetched as
// RGBA32F texels. A texel buffer, not a storage buffer: lavapipe fetches texels with vector
// gathers and reads storage buffers lane by lane (docs/performance.md); the bits are the same.
// Fetches of fields a variant never reads are removed by the compiler.
#ifndef SWATCHD_MATERIAL_FETCH_GLSL
#define SWATCHD_MATERIAL_FETCH_GLSL

const int GPU_MATERIAL_TEXELS = 12;  // sizeof(GpuMaterial) / 16

GpuMaterial fetch_material(uint job) {
  int t = int(job) * GPU_MATERIAL_TEXELS;
  GpuMaterial m;
  m.base_color = texelFetch(material_texels, t + 0);
  m.emissive = texelFetch(material_texels, t + 1);
  m.specular = texelFetch(material_texels, t + 2);
  m.params = texelFetch(material_texels, t + 3);
  m.flags = floatBitsToUint(texelFetch(material_texels, t + 4));
  m.transmission = texelFetch(material_texels, t + 5);
  m.attenuation = texelFetch(material_texels, t + 6);
  m.clearcoat = texelFetch(material_texels, t + 7);
  m.iridescence = texelFetch(material_texels, t + 8);
  m.sheen = texelFetch(material_texels, t + 9);
  m.anisotropy = texelFetch(material_texels, t + 10);
  m.reserved = texelFetch(material_texels, t + 11);
  return m;
}

#endif
