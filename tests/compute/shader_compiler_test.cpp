// compute/shader_compiler.hpp: the warm-up that workers run after they are ready. Its result is
// dropped there, so a warm-up shader that stopped compiling would go unseen but here.
#include <gtest/gtest.h>

#include "compute/shader_compiler.hpp"

namespace {

using namespace swatchd::compute;

TEST(ShaderCompiler, TheWarmUpShaderCompilesAndVariantsStillCompileAfterIt) {
  auto warm = warm_shader_compiler();
  EXPECT_TRUE(warm) << warm.error().detail;
  auto spirv = compile_compute_shader("swatch.comp", {{"MODEL_PHYSICAL", "1"}});
  ASSERT_TRUE(spirv) << spirv.error().detail;
  ASSERT_GT(spirv->size(), 5u);
  EXPECT_EQ((*spirv)[0], 0x07230203u);  // the SPIR-V magic number
}

}  // namespace
