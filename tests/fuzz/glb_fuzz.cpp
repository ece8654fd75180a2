// Fuzz target glb: a .glb upload through api::load_gltf (GLB header and chunk checks, the BIN
// chunk as buffer 0, bufferView ranges of embedded images; reliability threats T3-T5 in
// docs/threats.md), with the same fixed resources as gltf_json for external uris.
#include <string>

#include "api/gltf_upload.hpp"
#include "tests/fuzz/fuzz_resources.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace swatchd;
  api::Upload upload;
  upload.kind = api::Upload::Kind::Glb;
  upload.document = fuzz::bytes(data, size);
  upload.resources = fuzz::upload_resources();
  auto asset = api::load_gltf(upload, api::Limits{});
  if (!asset) fuzz::expect_not_internal(asset.error(), "load_gltf");
  if (asset) api::drop_unavailable_textures(*asset);
  return 0;
}
