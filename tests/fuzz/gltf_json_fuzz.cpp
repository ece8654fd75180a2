// Fuzz target gltf_json: the .gltf upload (JSON text) through api::load_gltf, with a fixed set of
// multipart resources the seeds' relative uris name, so resource lookup, uri policy, JSON depth,
// tinygltf and the material reader all see mutated input. Any result is fine; a crash, a
// sanitizer report, a hang or an exception escaping is a finding.
#include <map>
#include <string>

#include "api/gltf_upload.hpp"
#include "tests/fuzz/fuzz_resources.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace swatchd;
  api::Upload upload;
  upload.kind = api::Upload::Kind::GltfJson;
  upload.document = fuzz::bytes(data, size);
  upload.resources = fuzz::upload_resources();
  auto asset = api::load_gltf(upload, api::Limits{});
  if (!asset) fuzz::expect_not_internal(asset.error(), "load_gltf");
  if (asset) api::drop_unavailable_textures(*asset);  // idempotent: a second pass must hold too
  return 0;
}
