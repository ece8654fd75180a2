// compute/environment_store: a built-in environment prefiltered once is read back from the cache
// folder, or from the seed, with the bytes the prefilter computes and without running it, and a
// truncated, damaged, longer or foreign file is ignored and rewritten.
#include "compute/environment_store.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "compute/environment_cache.hpp"
#include "compute/pipeline_cache.hpp"
#include "tests/support/temp_dir.hpp"

namespace swatchd::compute {
namespace {

namespace fs = std::filesystem;

using test::TempDir;

std::unique_ptr<Device> device_with_cache(const std::string& dir) {
  auto d = Device::create("", dir);
  if (!d) {
    ADD_FAILURE() << "no Vulkan device: " << d.error().detail;
    return nullptr;
  }
  return std::move(*d);
}

PrefilterSettings small() {
  PrefilterSettings p;
  p.max_base_width = 32;
  p.specular_levels = 3;
  p.samples = 8;
  p.irradiance_width = 8;
  return p;
}

RenderSettings builtin(const std::string& name) {
  RenderSettings s;
  s.environment = name;
  return s;
}

// Texels, layout and CDF, one after the other.
std::vector<std::uint8_t> bytes_of(const PrefilteredEnvironment& env) {
  std::vector<std::uint8_t> out;
  for (const Buffer* b : {env.texels.get(), env.layout.get(), env.cdf.get()}) {
    const auto* p = b->as<std::uint8_t>();
    out.insert(out.end(), p, p + b->size());
  }
  return out;
}

// The environment a cache over `device` gives for the built-in `name`, as bytes.
std::vector<std::uint8_t> cached_bytes(Device& device, const std::string& name) {
  EnvironmentCache cache(device, {});
  auto env = cache.get(builtin(name), small());
  if (!env) {
    ADD_FAILURE() << env.error().detail;
    return {};
  }
  return bytes_of(**env);
}

std::vector<std::uint8_t> file_bytes(const fs::path& p) {
  auto data = read_cache_file(p.string(), 1u << 30);
  return data ? *data : std::vector<std::uint8_t>();
}

void write_bytes(const fs::path& p, const std::vector<std::uint8_t>& data) {
  std::ofstream(p, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data.data()), std::streamsize(data.size()));
}

TEST(ProgramBuildId, IsTheLinkersNoteInHex) {
  const std::string& id = program_build_id();
  ASSERT_GE(id.size(), 16u) << "the test binary was linked without --build-id";
  EXPECT_EQ(id.size() % 2, 0u);
  for (char c : id) EXPECT_TRUE(std::isxdigit(static_cast<unsigned char>(c))) << id;
  EXPECT_EQ(&program_build_id(), &id) << "read once";
}

TEST(EnvironmentStore, AStoredEnvironmentIsTheComputedOneReadWithoutAPrefilter) {
  TempDir dir{"swatchd-environment-store-"};
  auto plain = device_with_cache("");
  ASSERT_TRUE(plain);
  EXPECT_EQ(stored_environment_path(*plain, "builtin:sky", small()), "") << "no folder, no file";
  const std::vector<std::uint8_t> expected = cached_bytes(*plain, "sky");
  ASSERT_FALSE(expected.empty());

  auto first = device_with_cache(dir.path.string());
  ASSERT_TRUE(first);
  EXPECT_EQ(cached_bytes(*first, "sky"), expected);
  EXPECT_EQ(first->compiled_kernels(), 1u) << "prefilter.comp";
  const fs::path file = stored_environment_path(*first, "builtin:sky", small());
  ASSERT_FALSE(file.empty());
  ASSERT_TRUE(fs::exists(file)) << file;

  auto restarted = device_with_cache(dir.path.string());
  ASSERT_TRUE(restarted);
  EXPECT_EQ(cached_bytes(*restarted, "sky"), expected);
  EXPECT_EQ(restarted->compiled_kernels(), 0u) << "read from the file: nothing to prefilter";
}

TEST(EnvironmentStore, ATruncatedDamagedLongerOrForeignFileIsIgnoredAndRewritten) {
  TempDir dir{"swatchd-environment-store-"};
  std::vector<std::uint8_t> expected, good;
  fs::path file, studio_file;
  {
    auto d = device_with_cache(dir.path.string());
    ASSERT_TRUE(d);
    expected = cached_bytes(*d, "sky");
    file = stored_environment_path(*d, "builtin:sky", small());
    studio_file = stored_environment_path(*d, "builtin:studio", small());
    good = file_bytes(file);
    ASSERT_GT(good.size(), 200u);
  }
  struct Case {
    const char* what;
    std::vector<std::uint8_t> bytes;
  };
  std::vector<Case> cases;
  for (std::size_t n : {std::size_t(0), std::size_t(40), good.size() - 1})
    cases.push_back({"truncated", {good.begin(), good.begin() + std::ptrdiff_t(n)}});
  cases.push_back({"a key byte flipped (another build or device)", good});
  cases.back().bytes[56 + 10] ^= 1;  // the 56-byte header, "build ", then the id
  cases.push_back({"the last byte (of the CDF) flipped", good});
  cases.back().bytes.back() ^= 0x40;
  cases.push_back({"a byte more", good});
  cases.back().bytes.push_back(0);
  for (const Case& c : cases) {
    write_bytes(file, c.bytes);
    auto d = device_with_cache(dir.path.string());
    ASSERT_TRUE(d);
    EXPECT_FALSE(load_stored_environment(*d, "builtin:sky", small())) << c.what;
    EXPECT_EQ(cached_bytes(*d, "sky"), expected) << c.what;
    EXPECT_EQ(d->compiled_kernels(), 1u) << c.what << ": the file must not be used";
    EXPECT_EQ(file_bytes(file), good) << c.what << ": not rewritten";
  }
  // The sky's file under the studio's name: whole and unaltered, but another map.
  write_bytes(studio_file, good);
  auto d = device_with_cache(dir.path.string());
  ASSERT_TRUE(d);
  EXPECT_FALSE(load_stored_environment(*d, "builtin:studio", small()));
  EXPECT_TRUE(load_stored_environment(*d, "builtin:sky", small()));
}

TEST(EnvironmentStore, TheSeedServesAnEmptyCacheFolderWithoutAPrefilter) {
  TempDir seed{"swatchd-environment-seed-"}, cache{"swatchd-environment-cache-"};
  std::vector<std::uint8_t> expected;
  {
    auto maker = device_with_cache(seed.path.string());
    ASSERT_TRUE(maker);
    expected = cached_bytes(*maker, "sky");
  }
  ASSERT_FALSE(expected.empty());
  auto d = Device::create("", cache.path.string(), seed.path.string());
  ASSERT_TRUE(d) << d.error().detail;
  EXPECT_EQ(cached_bytes(**d, "sky"), expected);
  EXPECT_EQ((*d)->compiled_kernels(), 0u) << "read from the seed: nothing to prefilter";
  EXPECT_FALSE(fs::exists(stored_environment_path(**d, "builtin:sky", small())))
      << "nothing computed, nothing written to the cache folder";
  // A map the seed does not hold is prefiltered and kept in the cache folder, not the seed.
  EXPECT_FALSE(cached_bytes(**d, "studio").empty());
  EXPECT_EQ((*d)->compiled_kernels(), 1u);
  EXPECT_TRUE(fs::exists(stored_environment_path(**d, "builtin:studio", small())));
  auto seed_only = Device::create("", "", seed.path.string());
  ASSERT_TRUE(seed_only);
  EXPECT_FALSE(load_stored_environment(**seed_only, "builtin:studio", small()));
  EXPECT_TRUE(load_stored_environment(**seed_only, "builtin:sky", small()));
}

}  // namespace
}  // namespace swatchd::compute
