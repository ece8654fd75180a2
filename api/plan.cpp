#include "api/plan.hpp"

#include <cstdint>

namespace swatchd::api {

Expected<SwatchPlan> plan_swatches(const Asset& asset, const SwatchOptions& options,
                                   const Limits& limits) {
  if (asset.materials.empty())
    return make_error(ErrorCode::InvalidGltf,
                      "materials: the upload defines no material, so there is nothing to swatch",
                      {}, "/materials");
  std::vector<int> rows;
  if (options.materials.empty()) {
    for (const auto& m : asset.materials) rows.push_back(m.index);
  } else {
    for (const auto& sel : options.materials) {
      int found = -1;
      if (sel.index) {
        if (*sel.index < 0 || *sel.index >= static_cast<int>(asset.materials.size()))
          return make_error(ErrorCode::InvalidOption,
                            "material: index " + std::to_string(*sel.index) +
                                " does not exist; the upload has " +
                                std::to_string(asset.materials.size()) + " materials (0 to " +
                                std::to_string(asset.materials.size() - 1) + ")",
                            "material");
        found = *sel.index;
      } else {
        for (const auto& m : asset.materials)
          if (m.name == sel.name) {
            found = m.index;
            break;
          }
        if (found < 0) {
          std::string shown = sel.name.size() > 40 ? sel.name.substr(0, 40) + "..." : sel.name;
          return make_error(ErrorCode::InvalidOption,
                            "material: no material is named '" + shown + "'", "material");
        }
      }
      rows.push_back(found);
    }
  }
  const std::uint64_t count = std::uint64_t(rows.size()) * options.iors.size();
  if (count > static_cast<std::uint64_t>(limits.max_swatches))
    return make_error(ErrorCode::LimitExceeded,
                      "materials x IORs = " + std::to_string(count) + " swatches; at most " +
                          std::to_string(limits.max_swatches) + " per request",
                      "material");
  const std::uint64_t pixels = count * std::uint64_t(options.size) * options.size;
  if (pixels > limits.max_output_pixels)
    return make_error(ErrorCode::LimitExceeded,
                      "swatches x size^2 = " + std::to_string(pixels) +
                          " pixels, over the limit of " + std::to_string(limits.max_output_pixels),
                      "size");

  SwatchPlan plan;
  plan.rows = static_cast<int>(rows.size());
  plan.columns = static_cast<int>(options.iors.size());
  for (int r = 0; r < plan.rows; ++r) {
    const Material& m = asset.materials[rows[r]];
    for (int c = 0; c < plan.columns; ++c) {
      SwatchSpec s;
      s.row = r;
      s.column = c;
      s.material = rows[r];
      const IorChoice& choice = options.iors[c];
      s.ior = choice.from_material ? m.ior : choice.value;
      s.f0 = dielectric_f0(s.ior);
      s.warnings = m.warnings;
      if (m.unlit && !choice.from_material)
        s.warnings.push_back({"ior_ignored_unlit",
                              "the material is KHR_materials_unlit: its swatch does not depend on "
                              "the IOR asked for",
                              "/materials/" + std::to_string(m.index)});
      // The material's own ior = 0 is warned about in m.warnings already.
      if (!choice.from_material && choice.value == kInfiniteIorMode && m.ior != kInfiniteIorMode &&
          m.volume && m.thickness > 0.0f)
        s.warnings.push_back({"ior_zero_with_volume",
                              "ior = 0 (the infinite-IOR mode) asked for a volumetric material "
                              "(KHR_materials_volume thicknessFactor > 0): KHR_materials_specular "
                              "calls the two incompatible; rendered as asked",
                              "/materials/" + std::to_string(m.index)});
      plan.swatches.push_back(std::move(s));
    }
  }
  return plan;
}

}  // namespace swatchd::api
