// C++ mirror of compute/shaders/bindings.glsl: the binding number of every buffer and
// the ids of the specialization constants, by name (tests/compute/bindings_test.cpp checks that
// the two files agree).
#pragma once

#include <array>
#include <cstdint>

namespace swatchd::compute {

enum class Binding : std::uint32_t {
  Materials = 0,
  EnvTexels = 1,
  EnvLayout = 2,
  EnvCdf = 3,
  Lut = 4,
  SheenLut = 5,
  TextureTable = 6,
  Texels = 7,
  MaterialSlots = 8,
  Linear = 9,
  Truncation = 10,
  Accumulator = 11,
  Moments = 12,
  BatchSum = 13,
  Display = 14,
  PrefilterSource = 15,
  PrefilterSourceLayout = 16,
  ProbeQueries = 17,
  ProbeResults = 18,
  EnvTable = 19,
  Segments = 20,
};

enum class SpecConstant : std::uint32_t {
  WorkgroupX = 0,
  WorkgroupY = 1,
  LutSize = 2,
  SheenLutSize = 3,
  Background = 4,
  Tonemap = 5,
  Matte = 6,
  AaGrid = 7,
  Segments = 8,
};

// The GLSL names, for error messages and the agreement test.
struct BindingName {
  Binding binding;
  const char* glsl;
};
inline constexpr std::array<BindingName, 21> kBindingNames = {{
    {Binding::Materials, "BINDING_MATERIALS"},
    {Binding::EnvTexels, "BINDING_ENV_TEXELS"},
    {Binding::EnvLayout, "BINDING_ENV_LAYOUT"},
    {Binding::EnvCdf, "BINDING_ENV_CDF"},
    {Binding::Lut, "BINDING_LUT"},
    {Binding::SheenLut, "BINDING_SHEEN_LUT"},
    {Binding::TextureTable, "BINDING_TEXTURE_TABLE"},
    {Binding::Texels, "BINDING_TEXELS"},
    {Binding::MaterialSlots, "BINDING_MATERIAL_SLOTS"},
    {Binding::Linear, "BINDING_LINEAR"},
    {Binding::Truncation, "BINDING_TRUNCATION"},
    {Binding::Accumulator, "BINDING_ACCUMULATOR"},
    {Binding::Moments, "BINDING_MOMENTS"},
    {Binding::BatchSum, "BINDING_BATCH_SUM"},
    {Binding::Display, "BINDING_DISPLAY"},
    {Binding::PrefilterSource, "BINDING_PREFILTER_SOURCE"},
    {Binding::PrefilterSourceLayout, "BINDING_PREFILTER_SOURCE_LAYOUT"},
    {Binding::ProbeQueries, "BINDING_PROBE_QUERIES"},
    {Binding::ProbeResults, "BINDING_PROBE_RESULTS"},
    {Binding::EnvTable, "BINDING_ENV_TABLE"},
    {Binding::Segments, "BINDING_SEGMENTS"},
}};

struct SpecConstantName {
  SpecConstant id;
  const char* glsl;
};
inline constexpr std::array<SpecConstantName, 9> kSpecConstantNames = {{
    {SpecConstant::WorkgroupX, "SPEC_WORKGROUP_X"},
    {SpecConstant::WorkgroupY, "SPEC_WORKGROUP_Y"},
    {SpecConstant::LutSize, "SPEC_LUT_SIZE"},
    {SpecConstant::SheenLutSize, "SPEC_SHEEN_LUT_SIZE"},
    {SpecConstant::Background, "SPEC_BACKGROUND"},
    {SpecConstant::Tonemap, "SPEC_TONEMAP"},
    {SpecConstant::Matte, "SPEC_MATTE"},
    {SpecConstant::AaGrid, "SPEC_AA_GRID"},
    {SpecConstant::Segments, "SPEC_SEGMENTS"},
}};

// Every binding number appears once in the table, in order (so the table is the enum).
constexpr bool binding_table_is_the_enum() {
  for (std::size_t i = 0; i < kBindingNames.size(); ++i)
    if (std::uint32_t(kBindingNames[i].binding) != i) return false;
  for (std::size_t i = 0; i < kSpecConstantNames.size(); ++i)
    if (std::uint32_t(kSpecConstantNames[i].id) != i) return false;
  return true;
}
static_assert(binding_table_is_the_enum(), "kBindingNames must list every Binding once, in order");

// The GLSL name of a binding number ("BINDING_LUT"), or "an unnamed binding".
constexpr const char* binding_name(std::uint32_t binding) {
  return binding < kBindingNames.size() ? kBindingNames[binding].glsl : "an unnamed binding";
}

}  // namespace swatchd::compute
