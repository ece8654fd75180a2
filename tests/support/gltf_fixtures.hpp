// Test fixtures generated in code: glTF documents with N materials, as .gltf text, as GLB (with an
// optional BIN chunk), with data: uri or external (multipart) buffers and images; a tiny valid
// PNG encoder; raw GLB assembly for hostile containers. Needs only nlohmann.
//
//   GltfBuilder b;
//   b.material("red").base_color(1, 0, 0, 1).ior(1.33);
//   int img = b.image_embedded(make_png(2, 2));     // a bufferView in the binary buffer
//   b.material("tex").base_color_texture(b.texture(img));
//   std::string glb = b.glb();                      // BIN chunk = the binary buffer
//   std::string gltf = b.gltf_json();               // binary buffer as a data: uri
//   api::Upload up = b.upload_gltf();               // .gltf + b.resources() as multipart parts
//
// Escape hatches for hostile cases: MaterialBuilder::set / b.patch (JSON pointer, any value),
// b.mutate(fn) (edit the whole assembled document), make_glb_raw (any chunks, any header).
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/gltf_upload.hpp"

namespace swatchd::test {

using Json = nlohmann::json;

class MaterialBuilder {
 public:
  explicit MaterialBuilder(std::string name);

  MaterialBuilder& base_color(double r, double g, double b, double a = 1.0);
  MaterialBuilder& metallic(double v);
  MaterialBuilder& roughness(double v);
  MaterialBuilder& emissive(double r, double g, double b);
  MaterialBuilder& emissive_strength(double v);  // KHR_materials_emissive_strength
  MaterialBuilder& ior(double v);                // KHR_materials_ior
  MaterialBuilder& specular(double factor);      // KHR_materials_specular.specularFactor
  MaterialBuilder& specular_color(double r, double g, double b);
  MaterialBuilder& unlit();                                 // KHR_materials_unlit {}
  MaterialBuilder& spec_gloss(Json body = Json::object());  // KHR_materials_pbrSpecularGlossiness
  MaterialBuilder& transmission(double factor);             // KHR_materials_transmission
  MaterialBuilder& extension(const std::string& name, Json body = Json::object());
  MaterialBuilder& base_color_texture(int texture, int tex_coord = 0);
  MaterialBuilder& metallic_roughness_texture(int texture);
  MaterialBuilder& normal_texture(int texture, double scale = 1.0);
  MaterialBuilder& occlusion_texture(int texture, double strength = 1.0);
  MaterialBuilder& emissive_texture(int texture);
  // Raw: set any value at a JSON pointer relative to this material ("/pbrMetallicRoughness/x").
  MaterialBuilder& set(const std::string& pointer, Json value);

  const Json& json() const { return json_; }

 private:
  Json& ext(const std::string& name);
  Json json_;
};

class GltfBuilder {
 public:
  GltfBuilder();

  // Materials, in glTF order (references stay valid: deque).
  MaterialBuilder& material(std::string name = "");
  GltfBuilder& materials(int n);  // n more plain materials named "m<i>"

  // Images. Returns the image index.
  int image_embedded(const std::string& bytes,
                     const std::string& mime = "image/png");  // bufferView
  int image_data_uri(const std::string& bytes, const std::string& mime = "image/png");
  // External file `uri`; with bytes it is also a resource of upload_gltf(), without it is missing.
  int image_external(const std::string& uri, std::optional<std::string> bytes,
                     const std::string& mime = "image/png");
  int texture(int image, int sampler = -1);
  int sampler(Json body = Json::object());

  // A mesh (buffer + bufferView + accessor + mesh + node + scene) whose buffer is the external
  // file `uri` of `byte_length` bytes; with bytes it is a resource, without it is missing.
  GltfBuilder& mesh_with_external_buffer(const std::string& uri, std::size_t byte_length,
                                         std::optional<std::string> bytes = std::nullopt);
  // A raw buffer entry (e.g. uri "/etc/passwd"). Returns its index.
  int raw_buffer(Json body);

  GltfBuilder& use_extension(const std::string& name);
  GltfBuilder& require_extension(const std::string& name);
  GltfBuilder& resource(const std::string& name, std::string bytes);  // extra multipart part

  // Raw edits of the assembled document, applied in order by document().
  GltfBuilder& patch(const std::string& pointer, Json value);
  GltfBuilder& mutate(std::function<void(Json&)> fn);

  // Assembly. The binary buffer (embedded images) is buffer 0: no uri in glb(), a
  // data:application/octet-stream uri in gltf_json().
  Json document(bool for_glb) const;
  std::string gltf_json() const;
  std::string glb() const;
  const std::string& binary() const { return bin_; }
  const std::map<std::string, std::string>& resources() const { return resources_; }
  api::Upload upload_gltf() const;  // GltfJson + resources
  api::Upload upload_glb() const;   // Glb + resources

 private:
  void ensure_binary_buffer();
  Json base_;
  std::deque<MaterialBuilder> materials_;
  std::string bin_;
  bool has_bin_buffer_ = false;
  std::map<std::string, std::string> resources_;
  std::vector<std::function<void(Json&)>> edits_;
};

// ---- bytes -----------------------------------------------------------------------------------

std::string base64_encode(const std::string& bytes);
std::string data_uri(const std::string& mime, const std::string& bytes);

// A valid 8-bit RGBA PNG, w x h of one colour (zlib stored blocks, CRC-32, Adler-32 by hand).
std::string make_png(std::uint32_t w, std::uint32_t h, std::uint8_t r = 255, std::uint8_t g = 0,
                     std::uint8_t b = 0, std::uint8_t a = 255);
// A PNG whose IHDR claims w x h (e.g. 16384 x 16384) but whose IDAT holds only one row: a
// decompression-bomb shape that must never be decoded by the upload parser.
std::string make_png_claiming(std::uint32_t w, std::uint32_t h);
// JPEG magic (FF D8 FF E0) + a few bytes: enough for magic sniffing, not a decodable JPEG.
std::string fake_jpeg();

std::uint32_t crc32(const std::string& bytes);

// GLB from JSON text and an optional BIN chunk, padded as the spec says (JSON with spaces, BIN
// with zeros), header length exact.
std::string make_glb(const std::string& json_text, std::optional<std::string> bin = std::nullopt);

struct GlbChunk {
  std::uint32_t type = 0x4E4F534A;  // "JSON"; BIN = 0x004E4942
  std::string data;
  std::optional<std::uint32_t> length;  // override the length field (default data.size())
};
inline constexpr std::uint32_t kChunkJson = 0x4E4F534A;
inline constexpr std::uint32_t kChunkBin = 0x004E4942;
// No padding, no checks: the header's length field is total size unless overridden.
std::string make_glb_raw(const std::vector<GlbChunk>& chunks, std::uint32_t version = 2,
                         std::optional<std::uint32_t> total_length = std::nullopt,
                         std::uint32_t magic = 0x46546C67);

std::string le32(std::uint32_t v);

}  // namespace swatchd::test
