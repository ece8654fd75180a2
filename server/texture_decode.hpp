// Texture decoding for a render batch: the images of the textures the batch's materials sample,
// decoded from memory (PNG, JPEG or WebP, by magic bytes) to 8-bit RGBA, bounded, downscaled, and
// turned into compute::TextureImage; each job's texture slots are rewritten from glTF texture
// indices to indices into that list (RenderBatch::textures).
//
// How to call it (server/swatch_service.cpp, after batch.jobs is built, before render):
//
//   auto tex = resolve_textures(r.asset, batch.jobs, config_.limits);
//   if (!tex) return tex.error();                  // only internal errors; bad images are warnings
//   batch.textures = std::move(tex->textures);
//   for (std::size_t i = 0; i < batch.jobs.size(); ++i)   // jobs are built from plan.swatches
//     append tex->job_warnings[i] to r.plan.swatches[i].warnings;  // (also already appended to
//                                                                  //
//                                                                  batch.jobs[i].material.warnings)
//   log tex->images_decoded, tex->decoded_pixels, tex->decoded_bytes, tex->decode_ms
//
// Call it once per batch: on input every slot's TextureRef::texture indexes api::Asset::textures;
// on output it indexes the returned `textures` (or is -1).
//
// What is decoded: only images reachable from the jobs' materials (a material that is not
// rendered never has its images decoded), each image at most once; one TextureImage per distinct
// (image, sampler, colour space), colour space = api::texture_slot_is_srgb(slot), so a texture
// shared by several materials or IOR columns is stored once. EXT_texture_webp: a texture whose
// WebP image cannot be decoded samples its fallback (api::TextureSource::fallback_image, the core
// source when the extension is not required) instead, with no warning; without one it fails as
// below.
//
// Failures never fail the request; the slot is cleared (texture = -1: the factor alone applies)
// and that job gets a warning whose pointer is the slot's textureInfo (as api/ writes them:
// "/materials/2/pbrMetallicRoughness/baseColorTexture"; "" for a material index < 0) and whose
// detail names the material, the slot (api::texture_slot_name) and the image ("/images/N"):
//   texture_missing          texture index out of range, texture without a source image, image
//                            unavailable (not in the upload / not PNG, JPEG or WebP)
//   texture_undecodable      corrupt or unsupported bytes (the decoder failed)
//   texture_too_large        the header declares more than Limits::max_image_pixels pixels or a
//                            side over options.max_declared_side: refused before decoding
//                            (decompression bombs, T6 in docs/threats.md)
//   texture_budget_exceeded  decoding it would take the request over Limits::max_total_pixels
//   texture_downscaled       (the texture is kept) the texel budget of the batch forced a side
//                            below options.max_side
//
// Sizes: level 0 is downscaled (area-weighted box filter, in linear light for colour textures)
// so that neither side exceeds options.max_side (default 1024), keeping the aspect ratio. Why
// 1024: the sphere's centre is 3 world units from the camera, so at the default swatch size of
// 256 px a pixel there is 3 * 2 tan(15 deg) / 256 = 0.0063 units wide, i.e. 0.0063 / (2 pi) =
// 1/1000 in u (the UV wraps 2 pi around) and 0.0063 / pi = 1/500 in v: a 1000 x 500 texture is
// one texel per pixel at the centre, and 1024 covers it. At the 2048 px maximum ~8000 texels
// would be needed: a 1024 texture is magnified ~8x there, a memory trade-off (pass a larger
// max_side for big swatches if wanted). Then, if the batch's textures with their mip chains would
// exceed options.max_texel_bytes (default 96 MiB: lavapipe's storage-buffer range is 128 MiB),
// the side limit is halved until they fit (never below 16).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "api/error.hpp"
#include "api/gltf_upload.hpp"
#include "api/limits.hpp"
#include "compute/renderer.hpp"

namespace swatchd::server {

struct TextureDecodeOptions {
  int max_side = 1024;                      // stored level 0: neither side exceeds this
  int max_declared_side = 16384;            // header check, with Limits::max_image_pixels
  std::size_t max_texel_bytes = 96u << 20;  // all textures of the batch with mips (4 B/texel)
};

struct TextureResolution {
  std::vector<compute::TextureImage> textures;  // for RenderBatch::textures
  std::vector<api::Warnings> job_warnings;      // one entry per job, in job order
  int images_decoded = 0;                       // images whose pixels were decoded
  std::size_t decoded_pixels = 0;               // their width * height, as decoded
  std::size_t decoded_bytes = 0;                // their RGBA8 size as decoded (before downscaling)
  std::size_t texture_bytes = 0;                // RGBA8 bytes of `textures` (level 0)
  int side_limit = 0;                           // the side limit applied (max_side or less)
  double decode_ms = 0;                         // decoding + conversion + downscaling
};

api::Expected<TextureResolution> resolve_textures(const api::Asset& asset,
                                                  std::vector<compute::SwatchJob>& jobs,
                                                  const api::Limits& limits,
                                                  const TextureDecodeOptions& options = {});

// ---- the pieces, exposed for tests ------------------------------------------------------------

struct DecodedTexture {
  bool ok = false;
  std::string code;    // on failure: texture_undecodable, texture_too_large
  std::string reason;  // on failure: why, for the warning detail
  int declared_width = 0, declared_height = 0;  // from the header, once read (also on failure)
  int width = 0, height = 0;
  std::vector<std::uint8_t>
      rgba;  // width * height * 4, straight alpha, as stored (no colour conversion)
};

// PNG, JPEG or WebP bytes (by magic) -> 8-bit RGBA: grey -> (g, g, g, 255), grey+alpha ->
// (g, g, g, a), RGB -> (r, g, b, 255), 16-bit -> 8-bit (rounded). The declared size is checked
// against max_pixels and max_side before any pixel is decoded (PNG: its IHDR, WebP: its first
// VP8/VP8L/VP8X chunk, read by hand first; JPEG: the decoder's header).
DecodedTexture decode_texture_rgba8(const std::string& bytes, std::size_t max_pixels, int max_side);

// Area-weighted downscale of RGBA8 to nw x nh (<= w x h); colour (srgb) rgb is averaged in
// linear light, alpha linearly.
std::vector<std::uint8_t> downscale_rgba8(const std::vector<std::uint8_t>& rgba, int w, int h,
                                          int nw, int nh, bool srgb);

// The size that fits w x h within side x side, aspect ratio kept (each side rounded, >= 1).
void fit_within(int w, int h, int side, int& nw, int& nh);

}  // namespace swatchd::server
