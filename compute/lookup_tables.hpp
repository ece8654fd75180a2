// The integrators' precomputed tables: the GGX split-sum table (brdf_lut.comp, built when the
// renderer starts, or read from the device's cache folder) and the sheen albedo table (on the
// CPU, built by the first batch that has a sheen material, so that no other material pays for it
// at start-up).
#pragma once

#include <memory>
#include <mutex>

#include "api/error.hpp"
#include "compute/vulkan_device.hpp"

namespace swatchd::compute {

inline constexpr int kLutSize = 65;  // grid points per axis: roughness 0.25, 0.5 ... fall on it
inline constexpr int kSheenLutSize = 32;  // sheen albedo: N.V x sheen roughness in [0.07, 1]

// The table sizes as the swatch kernels take them (SPEC_LUT_SIZE, SPEC_SHEEN_LUT_SIZE).
SpecValues lookup_table_sizes();

class LookupTables {
 public:
  static api::Expected<std::unique_ptr<LookupTables>> create(Device& device);

  // vec4 per (mu, roughness): A, B, the Schlick-weighted cosine average, and E_avg(roughness).
  const Buffer& ggx() const { return *ggx_; }

  // The buffer for a kernel's BINDING_SHEEN_LUT: the sheen table (built on the first call with
  // `needed`), or, for variants that never read it, any buffer (the GGX table). Thread-safe.
  api::Expected<const Buffer*> sheen(bool needed);

 private:
  explicit LookupTables(Device& device) : device_(device) {}
  api::Status build_ggx();  // from the cache folder's file if it is this device's, else computed
  bool load_ggx();
  void save_ggx() const;
  api::Status compute_ggx();
  api::Status build_sheen();

  Device& device_;
  std::unique_ptr<Buffer> ggx_;
  std::mutex sheen_mutex_;
  std::unique_ptr<Buffer> sheen_;
};

}  // namespace swatchd::compute
