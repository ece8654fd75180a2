#include "api/material_reader.hpp"

#include <algorithm>
#include <string>

#include "api/extension_policy.hpp"
#include "api/texture_info.hpp"

namespace swatchd::api::upload {
namespace {

// Reads the fields of one material into `out`; each extension reader gets the extension's
// object and its pointer.
class MaterialReader {
 public:
  MaterialReader(std::size_t texture_count, Material& out)
      : texture_count_(texture_count), out_(out) {}

  Err texture(const json& obj, const char* key, const std::string& base, TextureSlot slot,
              Scale scale = Scale::None) {
    return read_texture_info(obj, key, base, texture_count_, scale, out_.texture(slot),
                             out_.warnings);
  }

  Err core(const json& m, const std::string& base);
  Err pbr_metallic_roughness(const json& pbr, const std::string& p);
  Err emissive_strength(const json& ext, const std::string& p);
  Err ior(const json& ext, const std::string& p);
  Err specular(const json& ext, const std::string& p);
  Err transmission(const json& ext, const std::string& p);
  Err volume(const json& ext, const std::string& p);
  Err dispersion(const json& ext, const std::string& p);
  Err clearcoat(const json& ext, const std::string& p);
  Err iridescence(const json& ext, const std::string& p);
  Err sheen(const json& ext, const std::string& p);
  Err anisotropy(const json& ext, const std::string& p);

 private:
  std::size_t texture_count_;
  Material& out_;
};

Err MaterialReader::core(const json& m, const std::string& base) {
  if (const json* name = member(m, "name")) {
    if (!name->is_string())
      return invalid(at(base, "name"), "name = " + show(*name) + " is not a string");
    out_.name = name->get<std::string>();
  }
  if (const json* pbr = member(m, "pbrMetallicRoughness")) {
    SWATCHD_TRY(pbr_metallic_roughness(*pbr, at(base, "pbrMetallicRoughness")));
  }
  SWATCHD_TRY(texture(m, "normalTexture", base, TextureSlot::Normal, Scale::NormalScale));
  SWATCHD_TRY(
      texture(m, "occlusionTexture", base, TextureSlot::Occlusion, Scale::OcclusionStrength));
  SWATCHD_TRY(texture(m, "emissiveTexture", base, TextureSlot::Emissive));
  SWATCHD_TRY(read_factor_array(m, "emissiveFactor", base, 0.0, 1.0, out_.emissive));
  // Validated though a swatch does not use them.
  if (const json* mode = member(m, "alphaMode")) {
    if (!mode->is_string() || (*mode != "OPAQUE" && *mode != "MASK" && *mode != "BLEND")) {
      return invalid(at(base, "alphaMode"),
                     "alphaMode = " + show(*mode) + " must be \"OPAQUE\", \"MASK\" or \"BLEND\"");
    }
  }
  if (member(m, "alphaCutoff") != nullptr) {
    float cutoff = 0.5f;
    SWATCHD_TRY(read_factor(m, "alphaCutoff", base, 0.0, HUGE_VAL, cutoff));
  }
  if (const json* ds = member(m, "doubleSided"); ds != nullptr && !ds->is_boolean()) {
    return invalid(at(base, "doubleSided"), "doubleSided = " + show(*ds) + " is not a boolean");
  }
  return std::nullopt;
}

Err MaterialReader::pbr_metallic_roughness(const json& pbr, const std::string& p) {
  SWATCHD_TRY(require_object(pbr, p, "pbrMetallicRoughness"));
  SWATCHD_TRY(read_factor_array(pbr, "baseColorFactor", p, 0.0, 1.0, out_.base_color));
  SWATCHD_TRY(read_factor(pbr, "metallicFactor", p, 0.0, 1.0, out_.metallic));
  SWATCHD_TRY(read_factor(pbr, "roughnessFactor", p, 0.0, 1.0, out_.roughness));
  SWATCHD_TRY(texture(pbr, "baseColorTexture", p, TextureSlot::BaseColor));
  return texture(pbr, "metallicRoughnessTexture", p, TextureSlot::MetallicRoughness);
}

Err MaterialReader::emissive_strength(const json& ext, const std::string& p) {
  return read_factor(ext, "emissiveStrength", p, 0.0, HUGE_VAL, out_.emissive_strength);
}

Err MaterialReader::ior(const json& ext, const std::string& p) {
  const json* ior = member(ext, "ior");
  if (ior == nullptr) return std::nullopt;
  const std::string pointer = at(p, "ior");
  double d = 0;
  SWATCHD_TRY(as_number(*ior, pointer, "ior", d));
  if (!is_valid_ior(d)) {
    return invalid(pointer, "ior = " + show(*ior) +
                                " is not a valid KHR_materials_ior value: it must be 0 (the "
                                "infinite-IOR mode) or >= 1");
  }
  out_.ior = d;
  return std::nullopt;
}

Err MaterialReader::specular(const json& ext, const std::string& p) {
  SWATCHD_TRY(read_factor(ext, "specularFactor", p, 0.0, 1.0, out_.specular));
  SWATCHD_TRY(read_factor_array(ext, "specularColorFactor", p, 0.0, HUGE_VAL, out_.specular_color));
  SWATCHD_TRY(texture(ext, "specularTexture", p, TextureSlot::Specular));
  return texture(ext, "specularColorTexture", p, TextureSlot::SpecularColor);
}

Err MaterialReader::transmission(const json& ext, const std::string& p) {
  SWATCHD_TRY(read_factor(ext, "transmissionFactor", p, 0.0, 1.0, out_.transmission));
  return texture(ext, "transmissionTexture", p, TextureSlot::Transmission);
}

// attenuationDistance has an exclusive minimum of 0 and is kept in double; it must still be a
// normal float (the renderer's precision), so (0, FLT_MIN) and (FLT_MAX, inf) are refused too,
// never rounded to 0 or infinity.
Err read_attenuation_distance(const json& ext, const std::string& p, double& out) {
  const json* v = member(ext, "attenuationDistance");
  if (v == nullptr) return std::nullopt;
  const std::string pointer = at(p, "attenuationDistance");
  const std::string name = "attenuationDistance";
  double d = 0;
  SWATCHD_TRY(as_number(*v, pointer, name, d));
  if (!(d > 0.0)) {
    return invalid(pointer,
                   name + " = " + show(*v) +
                       " must be > 0 (exclusive minimum 0; omit it for an infinite distance)");
  }
  if (d < FLT_MIN || d > FLT_MAX) {
    return invalid(pointer, name + " = " + show(*v) + " does not fit a float (it must be in [" +
                                bound(FLT_MIN) + ", " + bound(FLT_MAX) + "])");
  }
  out = d;
  return std::nullopt;
}

Err MaterialReader::volume(const json& ext, const std::string& p) {
  out_.volume = true;
  SWATCHD_TRY(read_factor(ext, "thicknessFactor", p, 0.0, HUGE_VAL, out_.thickness));
  SWATCHD_TRY(texture(ext, "thicknessTexture", p, TextureSlot::Thickness));
  SWATCHD_TRY(read_attenuation_distance(ext, p, out_.attenuation_distance));
  return read_factor_array(ext, "attenuationColor", p, 0.0, 1.0, out_.attenuation_color);
}

Err MaterialReader::dispersion(const json& ext, const std::string& p) {
  return read_factor(ext, "dispersion", p, 0.0, HUGE_VAL, out_.dispersion);
}

Err MaterialReader::clearcoat(const json& ext, const std::string& p) {
  SWATCHD_TRY(read_factor(ext, "clearcoatFactor", p, 0.0, 1.0, out_.clearcoat));
  SWATCHD_TRY(texture(ext, "clearcoatTexture", p, TextureSlot::Clearcoat));
  SWATCHD_TRY(read_factor(ext, "clearcoatRoughnessFactor", p, 0.0, 1.0, out_.clearcoat_roughness));
  SWATCHD_TRY(texture(ext, "clearcoatRoughnessTexture", p, TextureSlot::ClearcoatRoughness));
  return texture(ext, "clearcoatNormalTexture", p, TextureSlot::ClearcoatNormal,
                 Scale::NormalScale);
}

// iridescenceThicknessMinimum > Maximum is allowed: the spec only interpolates between them.
Err MaterialReader::iridescence(const json& ext, const std::string& p) {
  SWATCHD_TRY(read_factor(ext, "iridescenceFactor", p, 0.0, 1.0, out_.iridescence));
  SWATCHD_TRY(texture(ext, "iridescenceTexture", p, TextureSlot::Iridescence));
  SWATCHD_TRY(read_factor(ext, "iridescenceIor", p, 1.0, HUGE_VAL, out_.iridescence_ior));
  SWATCHD_TRY(read_factor(ext, "iridescenceThicknessMinimum", p, 0.0, HUGE_VAL,
                          out_.iridescence_thickness_min));
  SWATCHD_TRY(read_factor(ext, "iridescenceThicknessMaximum", p, 0.0, HUGE_VAL,
                          out_.iridescence_thickness_max));
  return texture(ext, "iridescenceThicknessTexture", p, TextureSlot::IridescenceThickness);
}

Err MaterialReader::sheen(const json& ext, const std::string& p) {
  SWATCHD_TRY(read_factor_array(ext, "sheenColorFactor", p, 0.0, 1.0, out_.sheen_color));
  SWATCHD_TRY(texture(ext, "sheenColorTexture", p, TextureSlot::SheenColor));
  SWATCHD_TRY(read_factor(ext, "sheenRoughnessFactor", p, 0.0, 1.0, out_.sheen_roughness));
  return texture(ext, "sheenRoughnessTexture", p, TextureSlot::SheenRoughness);
}

// anisotropyRotation has no bounds in the schema: any finite angle (a float) is valid.
Err MaterialReader::anisotropy(const json& ext, const std::string& p) {
  SWATCHD_TRY(read_factor(ext, "anisotropyStrength", p, 0.0, 1.0, out_.anisotropy_strength));
  SWATCHD_TRY(
      read_factor(ext, "anisotropyRotation", p, -HUGE_VAL, HUGE_VAL, out_.anisotropy_rotation));
  return texture(ext, "anisotropyTexture", p, TextureSlot::Anisotropy);
}

// The drawn extensions, in the order they are read.
using ExtensionReader = Err (MaterialReader::*)(const json&, const std::string&);
struct DrawnExtension {
  std::string_view name;
  ExtensionReader read;
};
const DrawnExtension kExtensionReaders[] = {
    {kEmissiveStrength, &MaterialReader::emissive_strength},
    {kIor, &MaterialReader::ior},
    {kSpecular, &MaterialReader::specular},
    {kTransmission, &MaterialReader::transmission},
    {kVolume, &MaterialReader::volume},
    {kDispersion, &MaterialReader::dispersion},
    {kClearcoat, &MaterialReader::clearcoat},
    {kIridescence, &MaterialReader::iridescence},
    {kSheen, &MaterialReader::sheen},
    {kAnisotropy, &MaterialReader::anisotropy},
};

// Material::extensions (sorted), each checked to be an object; extension_not_rendered for those
// neither drawn nor KHR_materials_pbrSpecularGlossiness (which has its own warning).
Err list_extensions(const json& exts, const std::string& e, Material& out) {
  SWATCHD_TRY(require_object(exts, e, "extensions"));
  for (const auto& [name, value] : exts.items()) {
    out.extensions.push_back(name);
    if (!value.is_object()) {
      return invalid(at(e, name), name + " = " + show(value) + " is not an object");
    }
  }
  std::sort(out.extensions.begin(), out.extensions.end());
  for (const auto& name : out.extensions) {
    if (is_drawn_extension(name) || name == kSpecGloss) continue;
    out.warnings.push_back({"extension_not_rendered",
                            name + " is not rendered yet: the swatch shows the material without it",
                            at(e, name)});
  }
  return std::nullopt;
}

}  // namespace

Err read_material(const json& m, std::size_t index, std::size_t texture_count, Material& out) {
  const std::string base = at("/materials", index);
  out = Material{};
  out.index = static_cast<int>(index);
  SWATCHD_TRY(require_object(m, base, "material"));
  MaterialReader reader(texture_count, out);
  SWATCHD_TRY(reader.core(m, base));

  const json* exts = member(m, "extensions");
  if (exts == nullptr) return std::nullopt;
  const std::string e = at(base, "extensions");
  SWATCHD_TRY(list_extensions(*exts, e, out));
  for (const DrawnExtension& x : kExtensionReaders) {
    if (const json* ext = member(*exts, std::string(x.name).c_str())) {
      SWATCHD_TRY((reader.*x.read)(*ext, at(e, x.name)));
    }
  }
  resolve_spec_conflicts(m, *exts, e, out);
  return std::nullopt;
}

}  // namespace swatchd::api::upload
