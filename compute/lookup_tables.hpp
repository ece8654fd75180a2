// The integrators' precomputed tables on the device: the GGX split-sum table (brdf_lut.comp,
// built when the renderer starts, or read from the device's cache folder) and the sheen albedo
// table (compute/sheen_albedo.hpp, computed at build time, copied in at start).
#pragma once

#include <memory>

#include "api/error.hpp"
#include "compute/sheen_albedo.hpp"
#include "compute/vulkan_device.hpp"

namespace swatchd::compute {

inline constexpr int kLutSize = 65;  // grid points per axis: roughness 0.25, 0.5 ... fall on it

// The table sizes as the swatch kernels take them (SPEC_LUT_SIZE, SPEC_SHEEN_LUT_SIZE).
SpecValues lookup_table_sizes();

class LookupTables {
 public:
  static api::Expected<std::unique_ptr<LookupTables>> create(Device& device);

  // vec4 per (mu, roughness): A, B, the Schlick-weighted cosine average, and E_avg(roughness).
  const Buffer& ggx() const { return *ggx_; }

  // kSheenAlbedo, for a kernel's BINDING_SHEEN_LUT.
  const Buffer& sheen() const { return *sheen_; }

 private:
  explicit LookupTables(Device& device) : device_(device) {}
  api::Status build_ggx();  // from the cache folder's file if it is this device's, else computed
  bool load_ggx();
  void save_ggx() const;
  api::Status compute_ggx();
  api::Status copy_sheen();

  Device& device_;
  std::unique_ptr<Buffer> ggx_;
  std::unique_ptr<Buffer> sheen_;
};

}  // namespace swatchd::compute
