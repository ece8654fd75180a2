// The on-disk caches of compute/pipeline_cache.hpp: the folder's default and the seed's, the
// pipeline cache file's header check, and a device and the GGX table that start from a good, a
// truncated or a foreign file, in the cache folder or in the seed.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "compute/lookup_tables.hpp"
#include "compute/pipeline_cache.hpp"
#include "compute/vulkan_device.hpp"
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

api::Expected<const Kernel*> probe_kernel(Device& d) {
  return d.kernel("fma_probe.comp", {}, {{64, 1}, 8, {}});
}

fs::path only_pipeline_file(const fs::path& dir) {
  fs::path found;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind("pipelines-", 0) == 0) found = e.path();
  return found;
}

void truncate_to(const fs::path& p, std::size_t bytes) {
  auto data = read_cache_file(p.string(), 1u << 30);
  ASSERT_TRUE(data);
  ASSERT_GT(data->size(), bytes);
  data->resize(bytes);
  std::ofstream(p, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data->data()), std::streamsize(bytes));
}

PipelineCacheIdentity identity() {
  PipelineCacheIdentity id{0x10005, 0x0000, {}};
  for (std::size_t i = 0; i < id.uuid.size(); ++i) id.uuid[i] = std::uint8_t(i * 7);
  return id;
}

std::vector<std::uint8_t> header(const PipelineCacheIdentity& id, std::uint32_t length = 32) {
  std::vector<std::uint8_t> h(32);
  const std::uint32_t words[4] = {length, 1, id.vendor, id.device};
  std::memcpy(h.data(), words, sizeof words);
  std::memcpy(h.data() + 16, id.uuid.data(), 16);
  return h;
}

TEST(PipelineCacheDir, VariableThenXdgThenHomeAndNoneTurnsItOff) {
  std::map<std::string, const char*> vars;
  const auto env = [&](const char* name) -> const char* {
    auto it = vars.find(name);
    return it == vars.end() ? nullptr : it->second;
  };
  EXPECT_EQ(pipeline_cache_dir(env), "");
  vars["HOME"] = "/home/u";
  EXPECT_EQ(pipeline_cache_dir(env), "/home/u/.cache/swatchd");
  vars["XDG_CACHE_HOME"] = "/xdg";
  EXPECT_EQ(pipeline_cache_dir(env), "/xdg/swatchd");
  vars["SWATCHD_PIPELINE_CACHE_DIR"] = "/var/cache/s";
  EXPECT_EQ(pipeline_cache_dir(env), "/var/cache/s");
  vars["SWATCHD_PIPELINE_CACHE_DIR"] = "none";
  EXPECT_EQ(pipeline_cache_dir(env), "");
}

TEST(SeedCacheDir, VariableThenTheBuildTreesThenTheInstalledOneAndNoneTurnsItOff) {
  TempDir dir{"swatchd-seed-dir-", true};
  std::map<std::string, const char*> vars;
  const auto env = [&](const char* name) -> const char* {
    auto it = vars.find(name);
    return it == vars.end() ? nullptr : it->second;
  };
  const std::string exe = (dir.path / "bin" / "swatchd").string();
  EXPECT_EQ(seed_cache_dir(env, exe), "") << "no folder beside the binary";
  EXPECT_EQ(seed_cache_dir(env, ""), "");
  fs::create_directories(dir.path / "share" / "swatchd" / "seed");
  EXPECT_EQ(fs::path(seed_cache_dir(env, exe)), dir.path / "share" / "swatchd" / "seed");
  fs::create_directories(dir.path / "bin" / "swatchd-seed");
  EXPECT_EQ(fs::path(seed_cache_dir(env, exe)), dir.path / "bin" / "swatchd-seed");
  vars["SWATCHD_SEED_DIR"] = "/opt/seed";
  EXPECT_EQ(seed_cache_dir(env, exe), "/opt/seed");
  vars["SWATCHD_SEED_DIR"] = "none";
  EXPECT_EQ(seed_cache_dir(env, exe), "");
  EXPECT_EQ(fs::path(running_executable()).filename(), "test_compute");
}

TEST(PipelineCacheHeader, AcceptsOnlyAWholeHeaderOfThisDevice) {
  const PipelineCacheIdentity id = identity();
  EXPECT_TRUE(pipeline_cache_header_matches(header(id), id));
  auto h = header(id);
  h.resize(31);
  EXPECT_FALSE(pipeline_cache_header_matches(h, id)) << "truncated header";
  EXPECT_FALSE(pipeline_cache_header_matches({}, id)) << "empty file";
  EXPECT_FALSE(pipeline_cache_header_matches(header(id, 64), id)) << "length past the file";
  EXPECT_FALSE(pipeline_cache_header_matches(header(id, 8), id)) << "length inside the header";
  PipelineCacheIdentity other = id;
  other.vendor ^= 1;
  EXPECT_FALSE(pipeline_cache_header_matches(header(other), id)) << "another vendor";
  other = id;
  other.uuid[15] ^= 1;
  EXPECT_FALSE(pipeline_cache_header_matches(header(other), id)) << "another driver build";
  h = header(id);
  h[4] = 2;
  EXPECT_FALSE(pipeline_cache_header_matches(h, id)) << "header version 2";
}

TEST(DevicePipelineCache, WritesItsFileAndReadsItBackAtTheNextStart) {
  TempDir dir{"swatchd-pipeline-cache-"};
  {
    auto d = device_with_cache(dir.path.string());
    ASSERT_TRUE(d);
    EXPECT_EQ(d->pipeline_cache_loaded_bytes(), 0u);
    ASSERT_TRUE(probe_kernel(*d));
  }
  const fs::path file = only_pipeline_file(dir.path);
  ASSERT_FALSE(file.empty()) << "no pipelines-*.bin in " << dir.path;
  const auto written = read_cache_file(file.string(), 1u << 30);
  ASSERT_TRUE(written);
  ASSERT_GE(written->size(), 32u);
  auto d = device_with_cache(dir.path.string());
  ASSERT_TRUE(d);
  EXPECT_EQ(d->pipeline_cache_loaded_bytes(), written->size());
  EXPECT_TRUE(probe_kernel(*d));
}

TEST(DevicePipelineCache, ATruncatedOrForeignFileIsIgnoredAndReplaced) {
  TempDir dir{"swatchd-pipeline-cache-"};
  {
    auto d = device_with_cache(dir.path.string());
    ASSERT_TRUE(d);
    ASSERT_TRUE(probe_kernel(*d));
  }
  const fs::path file = only_pipeline_file(dir.path);
  ASSERT_FALSE(file.empty());
  for (std::size_t bytes : {std::size_t(0), std::size_t(7), std::size_t(31)}) {
    truncate_to(file, bytes);
    auto d = device_with_cache(dir.path.string());
    ASSERT_TRUE(d);
    EXPECT_EQ(d->pipeline_cache_loaded_bytes(), 0u) << bytes << "-byte file";
    ASSERT_TRUE(probe_kernel(*d)) << "after a " << bytes << "-byte file";
    const auto rewritten = read_cache_file(file.string(), 1u << 30);
    ASSERT_TRUE(rewritten);
    EXPECT_GE(rewritten->size(), 32u)
        << "the file was not rewritten after a " << bytes << "-byte one";
  }
  // A header of another device: the same file name, bytes flipped in the UUID.
  auto data = read_cache_file(file.string(), 1u << 30);
  ASSERT_TRUE(data && data->size() >= 32);
  (*data)[20] ^= 0xff;
  std::ofstream(file, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data->data()), std::streamsize(data->size()));
  auto d = device_with_cache(dir.path.string());
  ASSERT_TRUE(d);
  EXPECT_EQ(d->pipeline_cache_loaded_bytes(), 0u);
  EXPECT_TRUE(probe_kernel(*d));
}

std::vector<std::uint8_t> ggx_bytes(const LookupTables& t) {
  const auto* p = t.ggx().as<std::uint8_t>();
  return {p, p + std::size_t(kLutSize) * kLutSize * 16};
}

TEST(GgxTableCache, ACachedTableIsTheComputedOneAndABadFileIsRecomputed) {
  TempDir dir{"swatchd-pipeline-cache-"};
  auto computed_dev = device_with_cache("");
  ASSERT_TRUE(computed_dev);
  auto computed = LookupTables::create(*computed_dev);
  ASSERT_TRUE(computed);
  const std::vector<std::uint8_t> expected = ggx_bytes(**computed);

  auto d = device_with_cache(dir.path.string());
  ASSERT_TRUE(d);
  {
    auto first = LookupTables::create(*d);
    ASSERT_TRUE(first);
    EXPECT_EQ(ggx_bytes(**first), expected);
  }
  const fs::path file = dir.path / "ggx-table.bin";
  ASSERT_TRUE(fs::exists(file));
  const std::size_t kernels = d->compiled_kernels();
  {
    auto cached = LookupTables::create(*d);
    ASSERT_TRUE(cached);
    EXPECT_EQ(ggx_bytes(**cached), expected);
    EXPECT_EQ(d->compiled_kernels(), kernels) << "read from the file, nothing to compile";
  }
  // Truncated, then a flipped key: both recomputed (the same bytes) and the file rewritten.
  truncate_to(file, 100);
  auto d2 = device_with_cache(dir.path.string());
  ASSERT_TRUE(d2);
  auto after_truncation = LookupTables::create(*d2);
  ASSERT_TRUE(after_truncation);
  EXPECT_EQ(ggx_bytes(**after_truncation), expected);
  EXPECT_EQ(d2->compiled_kernels(), 1u) << "a truncated file must not be used";
  auto data = read_cache_file(file.string(), 1u << 30);
  ASSERT_TRUE(data);
  ASSERT_GT(data->size(), 100u) << "not rewritten";
  (*data)[16] ^= 1;
  std::ofstream(file, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data->data()), std::streamsize(data->size()));
  auto d3 = device_with_cache(dir.path.string());
  ASSERT_TRUE(d3);
  auto after_key = LookupTables::create(*d3);
  ASSERT_TRUE(after_key);
  EXPECT_EQ(ggx_bytes(**after_key), expected);
  EXPECT_EQ(d3->compiled_kernels(), 1u) << "a file of another key must not be used";
}

// A seed (a folder made at build time) gives the table to a device whose cache folder lacks it,
// without a compile; a damaged seed is ignored, and the computed table goes to the cache folder.
TEST(GgxTableCache, TheSeedServesAnEmptyCacheFolderAndABadSeedIsRecomputed) {
  TempDir seed{"swatchd-ggx-seed-"}, cache{"swatchd-ggx-cache-"};
  std::vector<std::uint8_t> expected;
  {
    auto maker = device_with_cache(seed.path.string());
    ASSERT_TRUE(maker);
    auto made = LookupTables::create(*maker);
    ASSERT_TRUE(made);
    expected = ggx_bytes(**made);
  }
  const auto seeded = [&] {
    auto d = Device::create("", cache.path.string(), seed.path.string());
    EXPECT_TRUE(d) << d.error().detail;
    return d ? std::move(*d) : nullptr;
  };
  {
    auto d = seeded();
    ASSERT_TRUE(d);
    auto t = LookupTables::create(*d);
    ASSERT_TRUE(t);
    EXPECT_EQ(ggx_bytes(**t), expected);
    EXPECT_EQ(d->compiled_kernels(), 0u) << "read from the seed";
    EXPECT_FALSE(fs::exists(cache.path / "ggx-table.bin")) << "nothing computed, nothing written";
  }
  truncate_to(seed.path / "ggx-table.bin", 100);
  auto d = seeded();
  ASSERT_TRUE(d);
  auto t = LookupTables::create(*d);
  ASSERT_TRUE(t);
  EXPECT_EQ(ggx_bytes(**t), expected);
  EXPECT_EQ(d->compiled_kernels(), 1u) << "a truncated seed must not be used";
  EXPECT_TRUE(fs::exists(cache.path / "ggx-table.bin")) << "the computed table is kept";
  EXPECT_EQ(fs::file_size(seed.path / "ggx-table.bin"), 100u) << "the seed is only read";
}

}  // namespace
}  // namespace swatchd::compute
