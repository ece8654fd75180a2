#include "compute/shader_compiler.hpp"

#include <glslang/Public/ResourceLimits.h>
#include <glslang/Public/ShaderLang.h>
#include <glslang/SPIRV/GlslangToSpv.h>

#include <memory>
#include <mutex>

#include "compute/embedded_shaders.hpp"
#include "compute/fault_injection.hpp"

namespace swatchd::compute {
namespace {

const EmbeddedShader* find_shader(const std::string& name) {
  for (const auto& s : embedded_shaders())
    if (name == s.name) return &s;
  return nullptr;
}

// Resolves #include "x.glsl" against the embedded compute/shaders folder only.
class EmbeddedIncluder : public glslang::TShader::Includer {
 public:
  IncludeResult* includeLocal(const char* header, const char*, size_t depth) override {
    static const char kTooDeep[] = "include depth over 16";
    static const char kMissing[] = "no such file in compute/shaders";
    if (depth > 16) return new IncludeResult("", kTooDeep, sizeof kTooDeep - 1, nullptr);
    const EmbeddedShader* s = find_shader(header);
    if (!s) return new IncludeResult("", kMissing, sizeof kMissing - 1, nullptr);
    return new IncludeResult(s->name, s->source, std::char_traits<char>::length(s->source),
                             nullptr);
  }
  IncludeResult* includeSystem(const char* header, const char* includer, size_t depth) override {
    return includeLocal(header, includer, depth);
  }
  void releaseInclude(IncludeResult* result) override { delete result; }
};

void initialise_glslang_once() {
  static std::once_flag once;
  std::call_once(once, [] { glslang::InitializeProcess(); });
}

bool clean_token(const std::string& s) {
  return !s.empty() && s.find_first_of("|=\n\r") == std::string::npos;
}

// GLSL -> SPIR-V for Vulkan 1.2 (SPIR-V 1.5), #includes from the embedded shaders.
api::Expected<std::vector<std::uint32_t>> to_spirv(const char* name, const char* text,
                                                   const std::string& preamble) {
  const std::string shader = name;
  initialise_glslang_once();
  glslang::TShader glsl(EShLangCompute);
  glsl.setStringsWithLengthsAndNames(&text, nullptr, &name, 1);
  glsl.setPreamble(preamble.c_str());
  glsl.setEnvInput(glslang::EShSourceGlsl, EShLangCompute, glslang::EShClientVulkan, 100);
  glsl.setEnvClient(glslang::EShClientVulkan, glslang::EShTargetVulkan_1_2);
  glsl.setEnvTarget(glslang::EShTargetSpv, glslang::EShTargetSpv_1_5);
  EmbeddedIncluder includer;
  const auto messages = static_cast<EShMessages>(EShMsgSpvRules | EShMsgVulkanRules);
  if (!glsl.parse(GetDefaultResources(), 460, false, messages, includer))
    return api::make_error(api::ErrorCode::RenderFailed,
                           "shader " + shader + " failed to compile:\n" + glsl.getInfoLog());
  glslang::TProgram program;
  program.addShader(&glsl);
  if (!program.link(messages))
    return api::make_error(api::ErrorCode::RenderFailed,
                           "shader " + shader + " failed to link:\n" + program.getInfoLog());
  std::vector<std::uint32_t> spirv;
  spv::SpvBuildLogger logger;
  glslang::SpvOptions options;
  options.validate = false;
  glslang::GlslangToSpv(*program.getIntermediate(EShLangCompute), spirv, &logger, &options);
  if (spirv.empty())
    return api::make_error(api::ErrorCode::RenderFailed,
                           "shader " + shader + " produced no SPIR-V:\n" + logger.getAllMessages());
  return spirv;
}

}  // namespace

std::string variant_key(const std::string& shader, const Defines& defines) {
  std::string key = shader;
  for (const auto& [name, value] : defines) key += "|" + name + "=" + value;
  return key;
}

api::Expected<std::vector<std::uint32_t>> compile_compute_shader(const std::string& shader,
                                                                 const Defines& defines) {
  const EmbeddedShader* source = find_shader(shader);
  if (!source)
    return api::make_error(api::ErrorCode::Internal, "no embedded shader named " + shader);
  std::string preamble = "#extension GL_GOOGLE_include_directive : require\n";
  for (const auto& [name, value] : defines) {
    if (!clean_token(name) || !clean_token(value))
      return api::make_error(api::ErrorCode::Internal, "bad define in variant of " + shader);
    preamble += "#define " + name + " " + value + "\n";
  }
  if (fault_active(Fault::Shader)) preamble += "#error fault injected by SWATCHD_FAULT=shader\n";

  return to_spirv(source->name, source->source, preamble);
}

api::Status warm_shader_compiler() {
  static const char kEmpty[] = "#version 460\nlayout(local_size_x = 1) in;\nvoid main() {}\n";
  auto spirv = to_spirv("warm-up.comp", kEmpty, "");
  if (!spirv) return spirv.error();
  return api::ok_status();
}

}  // namespace swatchd::compute
