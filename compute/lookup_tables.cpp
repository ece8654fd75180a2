#include "compute/lookup_tables.hpp"

#include <algorithm>
#include <cstring>

#include "compute/embedded_shaders.hpp"
#include "compute/pipeline_cache.hpp"

namespace swatchd::compute {
namespace {

constexpr std::uint32_t kLutSamples = 2048;  // visible-normal samples per GGX table texel
constexpr Workgroup kLutWorkgroup{8, 8};

struct LutPush {
  std::uint32_t samples;
};

// The GGX table as a file of the cache folder: a magic line, the key, then the texels. The key
// covers what the table depends on: every embedded shader (brdf_lut.comp and its includes), the
// table's size and samples, and the device and driver that computed it, so a cached table is
// the bytes this device would compute.
constexpr char kLutMagic[16] = "swatchd-ggx-lt1";

std::uint64_t ggx_table_key(const DeviceInfo& info) {
  std::uint64_t h = fnv1a(nullptr, 0);
  for (const EmbeddedShader& s : embedded_shaders()) {
    h = fnv1a(s.name, std::strlen(s.name) + 1, h);
    h = fnv1a(s.source, std::strlen(s.source) + 1, h);
  }
  for (const std::string* t :
       {&info.device_name, &info.driver_name, &info.driver_info, &info.api_version})
    h = fnv1a(t->c_str(), t->size() + 1, h);
  const std::uint32_t sizes[2] = {std::uint32_t(kLutSize), kLutSamples};
  return fnv1a(sizes, sizeof sizes, h);
}

constexpr std::size_t kLutBytes = std::size_t(kLutSize) * kLutSize * 16;
constexpr std::size_t kLutFileBytes = sizeof kLutMagic + sizeof(std::uint64_t) + kLutBytes;

std::string ggx_table_path(const std::string& dir) {
  return dir.empty() ? std::string() : dir + "/ggx-table.bin";
}

}  // namespace

SpecValues lookup_table_sizes() {
  return {{SpecConstant::LutSize, kLutSize}, {SpecConstant::SheenLutSize, kSheenLutSize}};
}

api::Expected<std::unique_ptr<LookupTables>> LookupTables::create(Device& device) {
  std::unique_ptr<LookupTables> t(new LookupTables(device));
  if (auto st = t->build_ggx(); !st) return st.error();
  if (auto st = t->copy_sheen(); !st) return st.error();
  return t;
}

api::Status LookupTables::build_ggx() {
  if (load_ggx()) return api::ok_status();
  if (auto st = compute_ggx(); !st) return st;
  save_ggx();
  return api::ok_status();
}

bool LookupTables::load_ggx() {
  const std::uint64_t key = ggx_table_key(device_.info());
  for (const std::string& dir : device_.cache_read_dirs()) {
    auto file = read_cache_file(ggx_table_path(dir), kLutFileBytes);
    if (!file || file->size() != kLutFileBytes ||
        std::memcmp(file->data(), kLutMagic, sizeof kLutMagic) != 0 ||
        std::memcmp(file->data() + sizeof kLutMagic, &key, sizeof key) != 0)
      continue;
    auto lut = device_.create_buffer(kLutBytes);
    if (!lut) return false;
    std::memcpy((*lut)->data(), file->data() + sizeof kLutMagic + sizeof key, kLutBytes);
    ggx_ = std::move(*lut);
    return true;
  }
  return false;
}

void LookupTables::save_ggx() const {
  const std::string path = ggx_table_path(device_.cache_dir());
  if (path.empty()) return;
  std::vector<std::uint8_t> file(kLutFileBytes);
  const std::uint64_t key = ggx_table_key(device_.info());
  std::memcpy(file.data(), kLutMagic, sizeof kLutMagic);
  std::memcpy(file.data() + sizeof kLutMagic, &key, sizeof key);
  std::memcpy(file.data() + sizeof kLutMagic + sizeof key, ggx_->data(), kLutBytes);
  (void)write_cache_file(path, file.data(), file.size());  // best effort: next start recomputes
}

api::Status LookupTables::compute_ggx() {
  auto kernel =
      device_.kernel("brdf_lut.comp", {}, {kLutWorkgroup, sizeof(LutPush), lookup_table_sizes()});
  if (!kernel) return kernel.error();
  auto lut = device_.create_buffer(kLutBytes);
  if (!lut) return lut.error();
  ggx_ = std::move(*lut);
  if (auto st = device_.run({{*kernel,
                              {{Binding::Lut, ggx_.get()}},
                              push_bytes(LutPush{kLutSamples}),
                              groups_for(kLutSize, kLutWorkgroup.x),
                              groups_for(kLutSize, kLutWorkgroup.y),
                              1}});
      !st)
    return st;
  // Channel w: E_avg(roughness) = 2 Int_0^1 E(mu) mu dmu, E = A + B (trapezoid over the row),
  // the cosine-weighted average albedo that the Kulla-Conty lobe needs.
  float* t = ggx_->as<float>();
  for (int j = 0; j < kLutSize; ++j) {
    double e_avg = 0;
    for (int i = 0; i + 1 < kLutSize; ++i) {
      const double m0 = double(i) / (kLutSize - 1), m1 = double(i + 1) / (kLutSize - 1);
      const float* a = &t[(j * kLutSize + i) * 4];
      const float* b = &t[(j * kLutSize + i + 1) * 4];
      e_avg += 0.5 * ((a[0] + a[1]) * m0 + (b[0] + b[1]) * m1) * (m1 - m0);
    }
    for (int i = 0; i < kLutSize; ++i)
      t[(j * kLutSize + i) * 4 + 3] = float(std::min(2 * e_avg, 1.0));
  }
  return api::ok_status();
}

api::Status LookupTables::copy_sheen() {
  auto lut = device_.create_buffer(sizeof kSheenAlbedo);
  if (!lut) return lut.error();
  std::memcpy((*lut)->data(), kSheenAlbedo, sizeof kSheenAlbedo);
  sheen_ = std::move(*lut);
  return api::ok_status();
}

}  // namespace swatchd::compute
