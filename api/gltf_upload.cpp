// load_gltf: the steps of reading an upload, in order, each bounding what the next may see;
// docs/upload.md says why in this order. The steps live in json_read, glb, uri_policy,
// extension_policy, buffer_reader, image_reader, texture_reader, material_reader and
// document_reduction.
#include "api/gltf_upload.hpp"

#include <algorithm>
#include <new>
#include <string_view>

#include "api/buffer_reader.hpp"
#include "api/document_reduction.hpp"
#include "api/extension_policy.hpp"
#include "api/glb.hpp"
#include "api/image_reader.hpp"
#include "api/json_read.hpp"
#include "api/material_reader.hpp"
#include "api/texture_reader.hpp"

namespace swatchd::api {
namespace {

using namespace upload;

// The JSON text: the whole upload, or a GLB's JSON chunk once the container is checked (T3).
Err read_container(const Upload& upload, GlbParts& glb, std::string_view& text) {
  text = upload.document;
  if (upload.kind == Upload::Kind::Glb) {
    auto parts = parse_glb(upload.document);
    if (!parts) return parts.error();
    glb = parts.value();
    text = glb.json;
  }
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") {
    return malformed(
        "the glTF JSON starts with a byte-order mark; glTF requires UTF-8 without BOM");
  }
  return std::nullopt;
}

// T2: the depth is pre-scanned before anything recursive sees the text.
Err check_depth(std::string_view text, const Limits& limits) {
  if (json_depth_of(text, limits.max_json_depth) <= limits.max_json_depth) return std::nullopt;
  return make_error(ErrorCode::LimitExceeded, "JSON nesting depth exceeds max_json_depth = " +
                                                  std::to_string(limits.max_json_depth) +
                                                  " (SWATCHD_MAX_JSON_DEPTH)");
}

// nlohmann's parser is iterative; the root must be an object.
Err parse_json(std::string_view text, json& root) {
  try {
    root = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/true,
                       /*ignore_comments=*/false);
  } catch (const json::parse_error& e) {
    return malformed("the glTF JSON does not parse (syntax error at byte " +
                     std::to_string(e.byte) + ")");
  } catch (const json::exception&) {
    return malformed("the glTF JSON does not parse (a number is out of range)");
  }
  if (!root.is_object()) return malformed("the glTF JSON is not an object");
  return std::nullopt;
}

Err read_asset_version(const json& root, const json*& asset) {
  asset = member(root, "asset");
  if (asset == nullptr) return invalid("/asset", "asset is required");
  SWATCHD_TRY(require_object(*asset, "/asset", "asset"));
  const json* version = member(*asset, "version");
  if (version == nullptr || !version->is_string()) {
    return invalid("/asset/version", "asset.version is required and must be a string");
  }
  if (version->get<std::string>().rfind("2.", 0) != 0) {
    return invalid("/asset/version",
                   "asset.version = " + show(*version) + ": only glTF 2.x is supported");
  }
  return std::nullopt;
}

Err read_top_level(const json& root, TopLevel& top) {
  SWATCHD_TRY(read_asset_version(root, top.asset));
  SWATCHD_TRY(top_array(root, "materials", false, top.materials));
  SWATCHD_TRY(top_array(root, "textures", false, top.textures));
  SWATCHD_TRY(top_array(root, "samplers", false, top.samplers));
  SWATCHD_TRY(top_array(root, "images", false, top.images));
  SWATCHD_TRY(top_array(root, "bufferViews", false, top.views));
  SWATCHD_TRY(top_array(root, "buffers", false, top.buffers));
  SWATCHD_TRY(top_array(root, "extensionsUsed", true, top.used));
  return top_array(root, "extensionsRequired", true, top.required);
}

Err check_material_count(const json* materials, const Limits& limits) {
  if (count_of(materials) <= static_cast<std::size_t>(std::max(limits.max_materials, 0))) {
    return std::nullopt;
  }
  return make_error(ErrorCode::LimitExceeded,
                    "the upload has " + std::to_string(count_of(materials)) +
                        " materials; max_materials = " + std::to_string(limits.max_materials) +
                        " (SWATCHD_MAX_MATERIALS)",
                    {}, "/materials");
}

// Does the extensionsRequired array name `name`?
bool names_extension(const json* required, std::string_view name) {
  for (std::size_t i = 0; i < count_of(required); ++i)
    if ((*required)[i].is_string() && (*required)[i].get<std::string>() == name) return true;
  return false;
}

Err read_materials(const json* materials, std::size_t texture_count, std::vector<Material>& out) {
  out.resize(count_of(materials));
  for (std::size_t i = 0; i < out.size(); ++i) {
    SWATCHD_TRY(read_material((*materials)[i], i, texture_count, out[i]));
  }
  return std::nullopt;
}

Expected<Asset> load_impl(const Upload& upload, const Limits& limits) {
  if (upload.document.empty()) return malformed("the upload is empty: no glTF or GLB bytes");
  GlbParts glb;
  std::string_view text;
  SWATCHD_TRY(read_container(upload, glb, text));
  SWATCHD_TRY(check_depth(text, limits));
  json root;
  SWATCHD_TRY(parse_json(text, root));
  TopLevel top;
  SWATCHD_TRY(read_top_level(root, top));

  Asset out;
  SWATCHD_TRY(check_required_extensions(top.required, out.warnings));
  SWATCHD_TRY(check_material_count(top.materials, limits));
  std::vector<BufferInfo> buf;
  SWATCHD_TRY(read_buffers(top.buffers, upload.kind == Upload::Kind::Glb, buf));
  std::vector<ImageInfo> img;
  SWATCHD_TRY(read_images(top.images, top.views, buf, img));
  SWATCHD_TRY(read_samplers(top.samplers, out.samplers));
  SWATCHD_TRY(read_textures(top.textures, img.size(), count_of(top.samplers),
                            names_extension(top.required, kTextureWebp), out.textures));
  SWATCHD_TRY(read_materials(top.materials, count_of(top.textures), out.materials));
  SWATCHD_TRY(resolve_buffer_bytes(upload, glb, buf, out.warnings));

  auto loaded = cross_check_with_tinygltf(reduce_document(top, img, buf), out.materials.size(),
                                          out.textures.size(), img.size());
  if (!loaded) return loaded.error();
  SWATCHD_TRY(image_sources(upload, img, buf, *loaded, out.images, out.warnings));
  use_fallback_images(out);
  drop_unavailable_textures(out);
  return out;
}

// Why texture t of a slot cannot be sampled, or "" when it can.
std::string unavailable_because(const Asset& asset, std::size_t t) {
  if (t >= asset.textures.size()) return "texture " + std::to_string(t) + " does not exist";
  const int image = asset.textures[t].image;
  if (image < 0) {
    return "texture " + std::to_string(t) + " (/textures/" + std::to_string(t) +
           ") has no PNG, JPEG or WebP source image";
  }
  if (static_cast<std::size_t>(image) >= asset.images.size()) {
    return "texture " + std::to_string(t) + " names image " + std::to_string(image) +
           ", which does not exist";
  }
  const ImageSource& src = asset.images[static_cast<std::size_t>(image)];
  if (src.available) return "";
  return "texture " + std::to_string(t) + " samples image " + std::to_string(image) + " (" +
         src.pointer + "), which is unavailable (see the asset warnings)";
}

}  // namespace

// EXT_texture_webp: a texture whose WebP image is unavailable samples its core source instead.
void use_fallback_images(Asset& asset) {
  for (TextureSource& t : asset.textures) {
    if (t.fallback_image < 0 || t.image < 0) continue;
    if (asset.images[static_cast<std::size_t>(t.image)].available) continue;
    t.image = t.fallback_image;
    t.fallback_image = -1;
  }
}

void drop_unavailable_textures(Asset& asset) {
  for (Material& m : asset.materials) {
    for (int s = 0; s < kTextureSlotCount; ++s) {
      const auto slot = static_cast<TextureSlot>(s);
      TextureRef& ref = m.texture(slot);
      if (!ref.present()) continue;
      const std::string why = unavailable_because(asset, static_cast<std::size_t>(ref.texture));
      if (why.empty()) continue;
      const std::string name = texture_slot_name(slot);
      m.warnings.push_back(Warning{"texture_missing",
                                   "material " + std::to_string(m.index) + ": " + name + ": " +
                                       why + "; the slot is rendered without its texture",
                                   slot_pointer(m.index, slot)});
      ref.texture = -1;
    }
  }
}

Upload::Kind sniff_upload_kind(const std::string& bytes) {
  return bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0 ? Upload::Kind::Glb
                                                               : Upload::Kind::GltfJson;
}

int json_depth(const std::string& text, int limit) {
  return json_depth_of(text, limit);
}

Expected<Asset> load_gltf(const Upload& upload, const Limits& limits) {
  try {
    return load_impl(upload, limits);
  } catch (const std::bad_alloc&) {
    return make_error(ErrorCode::LimitExceeded, "out of memory while reading the glTF upload");
  } catch (...) {
    return make_error(ErrorCode::Internal, "unexpected failure while reading the glTF upload");
  }
}

}  // namespace swatchd::api
