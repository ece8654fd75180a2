// compute/spirv_cache: a variant's SPIR-V comes back from the cache folder as glslang compiled it,
// a device stores what it compiles, and a truncated, damaged, longer or foreign file is ignored.
#include "compute/spirv_cache.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "compute/pipeline_cache.hpp"
#include "compute/shader_compiler.hpp"
#include "compute/vulkan_device.hpp"
#include "tests/support/temp_dir.hpp"

namespace swatchd::compute {
namespace {

namespace fs = std::filesystem;

using test::TempDir;

void write_bytes(const std::string& p, const std::vector<std::uint8_t>& data) {
  std::ofstream(p, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data.data()), std::streamsize(data.size()));
}

const std::string kVariant = variant_key("fma_probe.comp", {});

TEST(SpirvCache, AStoredModuleIsTheCompiledOne) {
  TempDir dir{"swatchd-spirv-cache-", true};
  EXPECT_EQ(spirv_cache_path("", kVariant), "") << "no folder, no file";
  auto spirv = compile_compute_shader("fma_probe.comp", {});
  ASSERT_TRUE(spirv) << spirv.error().detail;
  EXPECT_FALSE(load_cached_spirv(dir.path.string(), kVariant)) << "nothing stored yet";
  store_cached_spirv(dir.path.string(), kVariant, *spirv);
  auto loaded = load_cached_spirv(dir.path.string(), kVariant);
  ASSERT_TRUE(loaded);
  EXPECT_EQ(*loaded, *spirv);
  EXPECT_NE(spirv_cache_path(dir.path.string(), kVariant),
            spirv_cache_path(dir.path.string(), variant_key("fma_probe.comp", {{"X", "1"}})));
}

TEST(SpirvCache, ADeviceStoresTheModulesItCompiles) {
  TempDir dir{"swatchd-spirv-cache-", true};
  auto d = Device::create("", dir.path.string());
  ASSERT_TRUE(d) << d.error().detail;
  ASSERT_TRUE((*d)->kernel("fma_probe.comp", {}, {{64, 1}, 8, {}}));
  auto loaded = load_cached_spirv(dir.path.string(), kVariant);
  ASSERT_TRUE(loaded) << "not stored by the compile";
  EXPECT_EQ(*loaded, *compile_compute_shader("fma_probe.comp", {}));
  // A restarted device builds the kernel from the stored module.
  auto again = Device::create("", dir.path.string());
  ASSERT_TRUE(again) << again.error().detail;
  EXPECT_TRUE((*again)->kernel("fma_probe.comp", {}, {{64, 1}, 8, {}}));
}

TEST(SpirvCache, ATruncatedDamagedLongerOrForeignFileIsIgnored) {
  TempDir dir{"swatchd-spirv-cache-", true};
  auto spirv = compile_compute_shader("fma_probe.comp", {});
  ASSERT_TRUE(spirv) << spirv.error().detail;
  store_cached_spirv(dir.path.string(), kVariant, *spirv);
  const std::string file = spirv_cache_path(dir.path.string(), kVariant);
  const auto good = read_cache_file(file, 1u << 24);
  ASSERT_TRUE(good && good->size() > 100);
  std::vector<std::pair<const char*, std::vector<std::uint8_t>>> cases;
  for (std::size_t n : {std::size_t(0), std::size_t(20), good->size() - 4})
    cases.push_back({"truncated", {good->begin(), good->begin() + std::ptrdiff_t(n)}});
  cases.push_back({"a key byte flipped (another build)", *good});
  cases.back().second[40 + 8] ^= 1;  // the 40-byte header, "build ", then the id
  cases.push_back({"the last word flipped", *good});
  cases.back().second.back() ^= 0x10;
  cases.push_back({"a word more", *good});
  cases.back().second.insert(cases.back().second.end(), 4, 0);
  for (const auto& [what, bytes] : cases) {
    write_bytes(file, bytes);
    EXPECT_FALSE(load_cached_spirv(dir.path.string(), kVariant)) << what;
  }
  // The probe's file under another variant's name: whole, but not that variant's.
  const std::string other = variant_key("fma_probe.comp", {{"OTHER", "1"}});
  write_bytes(spirv_cache_path(dir.path.string(), other), *good);
  EXPECT_FALSE(load_cached_spirv(dir.path.string(), other));
}

}  // namespace
}  // namespace swatchd::compute
