// resolve_spec_conflicts (api/material_reader.hpp): extension combinations the specs forbid or
// leave without effect, which still render, each a material warning at the extension's pointer.
#include <string>

#include "api/extension_policy.hpp"
#include "api/material_reader.hpp"

namespace swatchd::api::upload {
namespace {

class ConflictWarner {
 public:
  ConflictWarner(const json& exts, const std::string& e, Material& out)
      : exts_(exts), e_(e), out_(out) {}

  const json* ext(std::string_view name) const { return member(exts_, std::string(name).c_str()); }
  bool has(std::string_view name) const { return ext(name) != nullptr; }
  void warn(const char* code, std::string_view ext, std::string detail) {
    out_.warnings.push_back(Warning{
        code, "material " + std::to_string(out_.index) + ": " + std::move(detail), at(e_, ext)});
  }

  void with_unlit();
  void with_spec_gloss(bool has_fallback);
  void dispersion_without_volume();
  void volume_without_transmission();
  void ior_zero_with_volume();

 private:
  const json& exts_;
  const std::string& e_;
  Material& out_;
};

// KHR_materials_unlit wins: the other values are kept but have no effect.
void ConflictWarner::with_unlit() {
  if (has(kIor)) {
    warn("ior_with_unlit", kIor,
         "KHR_materials_ior has no effect on a KHR_materials_unlit material (the spec forbids the "
         "combination); the swatch shows the unlit base colour");
  }
  if (has(kSpecular)) {
    warn("specular_with_unlit", kSpecular,
         "KHR_materials_specular has no effect on a KHR_materials_unlit material; the swatch "
         "shows "
         "the unlit base colour");
  }
  if (has(kDispersion)) {
    warn("dispersion_with_unlit", kDispersion,
         "KHR_materials_dispersion must not be used with KHR_materials_unlit; the swatch shows "
         "the "
         "unlit base colour");
  }
  if (out_.spec_gloss) {
    warn("unlit_with_spec_gloss", kSpecGloss,
         "KHR_materials_pbrSpecularGlossiness together with KHR_materials_unlit: unlit wins");
  }
}

// KHR_materials_pbrSpecularGlossiness is not supported: the pbrMetallicRoughness fallback shows.
void ConflictWarner::with_spec_gloss(bool has_fallback) {
  if (has(kIor)) {
    warn("ior_with_spec_gloss", kIor,
         "KHR_materials_ior must not be used with KHR_materials_pbrSpecularGlossiness; the swatch "
         "renders the pbrMetallicRoughness fallback with this IOR");
  }
  if (has(kSpecular)) {
    warn("specular_with_spec_gloss", kSpecular,
         "KHR_materials_specular must not be used with KHR_materials_pbrSpecularGlossiness; the "
         "swatch renders the pbrMetallicRoughness fallback with it");
  }
  if (has(kDispersion)) {
    warn("dispersion_with_spec_gloss", kDispersion,
         "KHR_materials_dispersion must not be used with KHR_materials_pbrSpecularGlossiness; the "
         "swatch renders the pbrMetallicRoughness fallback with it");
  }
  if (!out_.unlit) {
    warn("spec_gloss_not_supported", kSpecGloss,
         std::string("KHR_materials_pbrSpecularGlossiness is not supported; the swatch shows the "
                     "pbrMetallicRoughness ") +
             (has_fallback ? "fallback" : "defaults (the material has no fallback)"));
  }
}

// The spec builds dispersion on the volume: without one it is rendered as 0.
void ConflictWarner::dispersion_without_volume() {
  const json* d = member(*ext(kDispersion), "dispersion");
  const std::string dispersion_shown = d != nullptr ? show(*d) : "0 (the default)";
  warn("dispersion_without_volume", kDispersion,
       "KHR_materials_dispersion without KHR_materials_volume: dispersion only applies to "
       "volumes, "
       "so dispersion = " +
           dispersion_shown + " is ignored (rendered as 0)");
  out_.dispersion = 0.0f;
}

void ConflictWarner::volume_without_transmission() {
  warn("volume_without_transmission", kVolume,
       "KHR_materials_volume without KHR_materials_transmission: the volume spec builds on a "
       "transmissive surface, so nothing enters this one and the volume has no effect");
}

// Transmission on a metal (metallic = 1) is valid and not warned about: the metal hides it.
void ConflictWarner::ior_zero_with_volume() {
  warn("ior_zero_with_volume", kIor,
       "ior = 0 (the infinite-IOR mode) on a volumetric material (KHR_materials_volume "
       "thicknessFactor "
       "> 0): KHR_materials_specular calls the two incompatible, as the IOR also sets the "
       "refraction; "
       "the swatch renders the ior = 0 mode (Fresnel exactly 1) as written");
}

}  // namespace

void resolve_spec_conflicts(const json& m, const json& exts, const std::string& e, Material& out) {
  ConflictWarner w(exts, e, out);
  out.unlit = w.has(kUnlit);
  out.spec_gloss = w.has(kSpecGloss);
  if (out.unlit) w.with_unlit();
  if (out.spec_gloss) w.with_spec_gloss(member(m, "pbrMetallicRoughness") != nullptr);
  if (w.has(kDispersion) && !out.volume) w.dispersion_without_volume();
  if (out.volume && !w.has(kTransmission) && !w.has(kDiffuseTransmission)) {
    w.volume_without_transmission();
  }
  if (out.ior == kInfiniteIorMode && out.volume && out.thickness > 0.0f) w.ior_zero_with_volume();
}

}  // namespace swatchd::api::upload
