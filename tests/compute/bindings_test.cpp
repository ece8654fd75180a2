// The shader binding contract: compute/shaders/bindings.glsl and its C++ mirror
// compute/bindings.hpp agree, no kernel writes a literal binding number or workgroup size, and
// the compiled kernels declare the buffers the C++ side binds, under the same numbers.
#include "compute/bindings.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <regex>
#include <set>
#include <string>

#include "compute/embedded_shaders.hpp"
#include "compute/shader_compiler.hpp"
#include "compute/shader_interface.hpp"

namespace swatchd::compute {
namespace {

std::string shader_source(const std::string& name) {
  for (const auto& s : embedded_shaders())
    if (name == s.name) return s.source;
  ADD_FAILURE() << "no embedded shader " << name;
  return "";
}

// NAME -> number, from the #define lines of bindings.glsl that start with `prefix`.
std::map<std::string, std::uint32_t> glsl_numbers(const std::string& prefix) {
  std::map<std::string, std::uint32_t> out;
  const std::string text = shader_source("bindings.glsl");
  const std::regex define("#define (" + prefix + "[A-Z0-9_]+) ([0-9]+)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), define);
       it != std::sregex_iterator(); ++it)
    out[(*it)[1]] = std::uint32_t(std::stoul((*it)[2]));
  return out;
}

std::vector<std::uint32_t> declared_buffers(const std::string& shader, const Defines& defines) {
  auto spirv = compile_compute_shader(shader, defines);
  EXPECT_TRUE(spirv) << (spirv ? "" : spirv.error().detail);
  if (!spirv) return {};
  auto interface = read_shader_interface(*spirv, shader);
  EXPECT_TRUE(interface) << (interface ? "" : interface.error().detail);
  return interface ? interface->buffers : std::vector<std::uint32_t>{};
}

std::vector<std::uint32_t> numbers(std::initializer_list<Binding> bindings) {
  std::set<std::uint32_t> s;
  for (Binding b : bindings) s.insert(std::uint32_t(b));
  return {s.begin(), s.end()};
}

TEST(Bindings, GlslAndCppNameTheSameBuffersWithTheSameNumbers) {
  const auto glsl = glsl_numbers("BINDING_");
  std::map<std::string, std::uint32_t> cpp;
  for (const auto& b : kBindingNames) cpp[b.glsl] = std::uint32_t(b.binding);
  EXPECT_EQ(glsl, cpp);
  std::set<std::uint32_t> distinct;
  for (const auto& [name, n] : glsl)
    EXPECT_TRUE(distinct.insert(n).second) << name << " reuses " << n;
}

TEST(Bindings, GlslAndCppNameTheSameSpecializationConstants) {
  std::map<std::string, std::uint32_t> cpp;
  for (const auto& c : kSpecConstantNames) cpp[c.glsl] = std::uint32_t(c.id);
  EXPECT_EQ(glsl_numbers("SPEC_"), cpp);
}

TEST(Bindings, NoKernelWritesALiteralBindingOrWorkgroupSize) {
  const std::regex literal_binding("binding\\s*=\\s*[0-9]");
  const std::regex literal_size("local_size_[xyz]\\s*=\\s*[0-9]+");
  int kernels = 0;
  for (const auto& s : embedded_shaders()) {
    const std::string name = s.name, text = s.source;
    EXPECT_FALSE(std::regex_search(text, literal_binding)) << name;
    if (name.size() < 5 || name.substr(name.size() - 5) != ".comp") continue;
    ++kernels;
    EXPECT_NE(text.find("#include \"bindings.glsl\""), std::string::npos) << name;
    EXPECT_FALSE(std::regex_search(text, literal_size)) << name;
  }
  EXPECT_GE(kernels, 7);
}

TEST(Bindings, BothSwatchKernelsBindTheTablesUnderTheSameNumbers) {
  const auto split_sum = declared_buffers("swatch.comp", {{"MODEL_PHYSICAL", "1"}});
  const auto monte_carlo = declared_buffers("swatch_mc.comp", {{"MODEL_PHYSICAL", "1"}});
  EXPECT_EQ(split_sum, numbers({Binding::Materials, Binding::EnvTexels, Binding::EnvLayout,
                                Binding::Lut, Binding::SheenLut, Binding::TextureTable,
                                Binding::Texels, Binding::MaterialSlots, Binding::Linear,
                                Binding::Truncation, Binding::Segments}));
  EXPECT_EQ(monte_carlo, numbers({Binding::Materials, Binding::EnvTexels, Binding::EnvLayout,
                                  Binding::EnvCdf, Binding::Lut, Binding::SheenLut,
                                  Binding::TextureTable, Binding::Texels, Binding::MaterialSlots,
                                  Binding::Accumulator, Binding::Moments, Binding::BatchSum}));
}

TEST(Bindings, TheOtherKernelsDeclareTheirNamedBuffers) {
  EXPECT_EQ(declared_buffers("brdf_lut.comp", {}), numbers({Binding::Lut}));
  EXPECT_EQ(declared_buffers("tonemap.comp", {}), numbers({Binding::Linear, Binding::Display}));
  EXPECT_EQ(
      declared_buffers("prefilter.comp", {}),
      numbers({Binding::PrefilterSource, Binding::EnvTexels, Binding::PrefilterSourceLayout}));
}

TEST(ShaderInterface, ReadsTheSpecializationConstantsAKernelTakes) {
  auto spirv = compile_compute_shader("swatch.comp", {{"MODEL_PHYSICAL", "1"}});
  ASSERT_TRUE(spirv) << spirv.error().detail;
  auto interface = read_shader_interface(*spirv, "swatch.comp");
  ASSERT_TRUE(interface) << interface.error().detail;
  EXPECT_EQ(interface->spec_constants,
            (std::vector<std::uint32_t>{
                std::uint32_t(SpecConstant::WorkgroupX), std::uint32_t(SpecConstant::WorkgroupY),
                std::uint32_t(SpecConstant::LutSize), std::uint32_t(SpecConstant::SheenLutSize),
                std::uint32_t(SpecConstant::Background), std::uint32_t(SpecConstant::Tonemap),
                std::uint32_t(SpecConstant::Matte), std::uint32_t(SpecConstant::AaGrid),
                std::uint32_t(SpecConstant::Segments)}));
}

// The material, the environment's texels, the GGX table, the environment table and the segments
// are read as texel buffers (lavapipe fetches texels with vector gathers, storage buffers lane by
// lane), the environment's layout as a uniform buffer (read at one index by every lane: loaded
// once); every other binding, and every buffer a kernel writes, is a storage buffer.
TEST(ShaderInterface, TellsTheTexelBuffersFromTheStorageBuffers) {
  auto spirv = compile_compute_shader("swatch.comp", {{"MODEL_PHYSICAL", "1"}, {"ENV_TABLE", "1"}});
  ASSERT_TRUE(spirv) << spirv.error().detail;
  auto interface = read_shader_interface(*spirv, "swatch.comp");
  ASSERT_TRUE(interface) << interface.error().detail;
  EXPECT_EQ(interface->texel_buffers, numbers({Binding::Materials, Binding::EnvTexels, Binding::Lut,
                                               Binding::EnvTable, Binding::Segments}));
  for (std::uint32_t b : interface->texel_buffers)
    EXPECT_TRUE(std::binary_search(interface->buffers.begin(), interface->buffers.end(), b)) << b;
  EXPECT_TRUE(std::binary_search(interface->buffers.begin(), interface->buffers.end(),
                                 std::uint32_t(Binding::Materials)));
  EXPECT_EQ(interface->uniform_buffers, numbers({Binding::EnvLayout}));
  EXPECT_TRUE(std::binary_search(interface->buffers.begin(), interface->buffers.end(),
                                 std::uint32_t(Binding::EnvLayout)));
  auto mc = compile_compute_shader("swatch_mc.comp", {{"MODEL_GLTF", "1"}});
  ASSERT_TRUE(mc) << mc.error().detail;
  auto mc_interface = read_shader_interface(*mc, "swatch_mc.comp");
  ASSERT_TRUE(mc_interface) << mc_interface.error().detail;
  EXPECT_EQ(mc_interface->texel_buffers,
            numbers({Binding::Materials, Binding::EnvTexels, Binding::Lut}));
  EXPECT_EQ(mc_interface->uniform_buffers, numbers({Binding::EnvLayout}));
  auto table = compile_compute_shader("env_table.comp", {});
  ASSERT_TRUE(table) << table.error().detail;
  auto table_interface = read_shader_interface(*table, "env_table.comp");
  ASSERT_TRUE(table_interface) << table_interface.error().detail;
  EXPECT_EQ(table_interface->uniform_buffers, numbers({Binding::EnvLayout}));
  auto writer = compile_compute_shader("brdf_lut.comp", {});  // it writes the table: storage
  ASSERT_TRUE(writer) << writer.error().detail;
  auto writer_interface = read_shader_interface(*writer, "brdf_lut.comp");
  ASSERT_TRUE(writer_interface) << writer_interface.error().detail;
  EXPECT_TRUE(writer_interface->texel_buffers.empty());
  EXPECT_TRUE(writer_interface->uniform_buffers.empty());
  // The prefilter reads its source and the source's level records as texels and writes the
  // levels into a storage buffer.
  auto prefilter = compile_compute_shader("prefilter.comp", {});
  ASSERT_TRUE(prefilter) << prefilter.error().detail;
  auto prefilter_interface = read_shader_interface(*prefilter, "prefilter.comp");
  ASSERT_TRUE(prefilter_interface) << prefilter_interface.error().detail;
  EXPECT_EQ(prefilter_interface->texel_buffers,
            numbers({Binding::PrefilterSource, Binding::PrefilterSourceLayout}));
  EXPECT_TRUE(std::binary_search(prefilter_interface->buffers.begin(),
                                 prefilter_interface->buffers.end(),
                                 std::uint32_t(Binding::EnvTexels)));
}

TEST(ShaderInterface, RejectsWhatIsNotSpirv) {
  auto r = read_shader_interface({1, 2, 3, 4, 5, 6}, "x.comp");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().detail.find("not a SPIR-V module"), std::string::npos);
  auto truncated = read_shader_interface({0x07230203, 0, 0, 0, 0, (9u << 16) | 71u}, "y.comp");
  ASSERT_FALSE(truncated);
  EXPECT_NE(truncated.error().detail.find("truncated"), std::string::npos);
}

}  // namespace
}  // namespace swatchd::compute
