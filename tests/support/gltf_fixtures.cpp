#include "tests/support/gltf_fixtures.hpp"

#include "api/base64.hpp"

#include <array>
#include <stdexcept>

namespace swatchd::test {

// ---- MaterialBuilder -------------------------------------------------------------------------

MaterialBuilder::MaterialBuilder(std::string name) : json_(Json::object()) {
  if (!name.empty()) json_["name"] = std::move(name);
}

Json& MaterialBuilder::ext(const std::string& name) {
  Json& e = json_["extensions"][name];
  if (e.is_null()) e = Json::object();
  return e;
}

MaterialBuilder& MaterialBuilder::base_color(double r, double g, double b, double a) {
  json_["pbrMetallicRoughness"]["baseColorFactor"] = {r, g, b, a};
  return *this;
}
MaterialBuilder& MaterialBuilder::metallic(double v) {
  json_["pbrMetallicRoughness"]["metallicFactor"] = v;
  return *this;
}
MaterialBuilder& MaterialBuilder::roughness(double v) {
  json_["pbrMetallicRoughness"]["roughnessFactor"] = v;
  return *this;
}
MaterialBuilder& MaterialBuilder::emissive(double r, double g, double b) {
  json_["emissiveFactor"] = {r, g, b};
  return *this;
}
MaterialBuilder& MaterialBuilder::emissive_strength(double v) {
  ext("KHR_materials_emissive_strength")["emissiveStrength"] = v;
  return *this;
}
MaterialBuilder& MaterialBuilder::ior(double v) {
  ext("KHR_materials_ior")["ior"] = v;
  return *this;
}
MaterialBuilder& MaterialBuilder::specular(double factor) {
  ext("KHR_materials_specular")["specularFactor"] = factor;
  return *this;
}
MaterialBuilder& MaterialBuilder::specular_color(double r, double g, double b) {
  ext("KHR_materials_specular")["specularColorFactor"] = {r, g, b};
  return *this;
}
MaterialBuilder& MaterialBuilder::unlit() {
  ext("KHR_materials_unlit");
  return *this;
}
MaterialBuilder& MaterialBuilder::spec_gloss(Json body) {
  json_["extensions"]["KHR_materials_pbrSpecularGlossiness"] = std::move(body);
  return *this;
}
MaterialBuilder& MaterialBuilder::transmission(double factor) {
  ext("KHR_materials_transmission")["transmissionFactor"] = factor;
  return *this;
}
MaterialBuilder& MaterialBuilder::extension(const std::string& name, Json body) {
  json_["extensions"][name] = std::move(body);
  return *this;
}
MaterialBuilder& MaterialBuilder::base_color_texture(int texture, int tex_coord) {
  json_["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", texture}, {"texCoord", tex_coord}};
  return *this;
}
MaterialBuilder& MaterialBuilder::metallic_roughness_texture(int texture) {
  json_["pbrMetallicRoughness"]["metallicRoughnessTexture"] = {{"index", texture}};
  return *this;
}
MaterialBuilder& MaterialBuilder::normal_texture(int texture, double scale) {
  json_["normalTexture"] = {{"index", texture}, {"scale", scale}};
  return *this;
}
MaterialBuilder& MaterialBuilder::occlusion_texture(int texture, double strength) {
  json_["occlusionTexture"] = {{"index", texture}, {"strength", strength}};
  return *this;
}
MaterialBuilder& MaterialBuilder::emissive_texture(int texture) {
  json_["emissiveTexture"] = {{"index", texture}};
  return *this;
}
MaterialBuilder& MaterialBuilder::set(const std::string& pointer, Json value) {
  json_[Json::json_pointer(pointer)] = std::move(value);
  return *this;
}

// ---- GltfBuilder -----------------------------------------------------------------------------

GltfBuilder::GltfBuilder() {
  base_ = Json::object();
  base_["asset"] = {{"version", "2.0"}, {"generator", "swatchd tests"}};
}

MaterialBuilder& GltfBuilder::material(std::string name) {
  return materials_.emplace_back(std::move(name));
}

GltfBuilder& GltfBuilder::materials(int n) {
  for (int i = 0; i < n; ++i) material("m" + std::to_string(materials_.size()));
  return *this;
}

void GltfBuilder::ensure_binary_buffer() {
  if (has_bin_buffer_) return;
  // Buffer 0 is the binary buffer; raw buffers / mesh buffers are appended after it.
  if (base_.contains("buffers")) {
    base_["buffers"].insert(base_["buffers"].begin(), Json::object());
    for (auto& view : base_["bufferViews"]) view["buffer"] = view["buffer"].get<int>() + 1;
  } else {
    base_["buffers"] = Json::array({Json::object()});
  }
  has_bin_buffer_ = true;
}

int GltfBuilder::image_embedded(const std::string& bytes, const std::string& mime) {
  ensure_binary_buffer();
  while (bin_.size() % 4 != 0) bin_.push_back('\0');
  const std::size_t offset = bin_.size();
  bin_ += bytes;
  Json& views = base_["bufferViews"];
  if (views.is_null()) views = Json::array();
  views.push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes.size()}});
  Json& images = base_["images"];
  if (images.is_null()) images = Json::array();
  images.push_back({{"bufferView", views.size() - 1}, {"mimeType", mime}});
  return static_cast<int>(images.size() - 1);
}

int GltfBuilder::image_data_uri(const std::string& bytes, const std::string& mime) {
  Json& images = base_["images"];
  if (images.is_null()) images = Json::array();
  images.push_back({{"uri", data_uri(mime, bytes)}, {"mimeType", mime}});
  return static_cast<int>(images.size() - 1);
}

int GltfBuilder::image_external(const std::string& uri, std::optional<std::string> bytes,
                                const std::string& mime) {
  Json& images = base_["images"];
  if (images.is_null()) images = Json::array();
  images.push_back({{"uri", uri}, {"mimeType", mime}});
  if (bytes) resources_[uri] = std::move(*bytes);
  return static_cast<int>(images.size() - 1);
}

int GltfBuilder::texture(int image, int sampler) {
  Json& textures = base_["textures"];
  if (textures.is_null()) textures = Json::array();
  Json t = {{"source", image}};
  if (sampler >= 0) t["sampler"] = sampler;
  textures.push_back(std::move(t));
  return static_cast<int>(textures.size() - 1);
}

int GltfBuilder::sampler(Json body) {
  Json& samplers = base_["samplers"];
  if (samplers.is_null()) samplers = Json::array();
  samplers.push_back(std::move(body));
  return static_cast<int>(samplers.size() - 1);
}

int GltfBuilder::raw_buffer(Json body) {
  Json& buffers = base_["buffers"];
  if (buffers.is_null()) buffers = Json::array();
  buffers.push_back(std::move(body));
  return static_cast<int>(buffers.size() - 1);
}

GltfBuilder& GltfBuilder::mesh_with_external_buffer(const std::string& uri, std::size_t byte_length,
                                                    std::optional<std::string> bytes) {
  const int buffer = raw_buffer({{"uri", uri}, {"byteLength", byte_length}});
  Json& views = base_["bufferViews"];
  if (views.is_null()) views = Json::array();
  views.push_back({{"buffer", buffer}, {"byteLength", byte_length}, {"target", 34962}});
  Json& accessors = base_["accessors"];
  if (accessors.is_null()) accessors = Json::array();
  accessors.push_back({{"bufferView", views.size() - 1},
                       {"componentType", 5126},
                       {"count", byte_length / 12},
                       {"type", "VEC3"},
                       {"min", {-1, -1, -1}},
                       {"max", {1, 1, 1}}});
  Json& meshes = base_["meshes"];
  if (meshes.is_null()) meshes = Json::array();
  Json primitive = {{"attributes", {{"POSITION", accessors.size() - 1}}}};
  if (!materials_.empty()) primitive["material"] = 0;
  meshes.push_back({{"primitives", Json::array({primitive})}});
  Json& nodes = base_["nodes"];
  if (nodes.is_null()) nodes = Json::array();
  nodes.push_back({{"mesh", meshes.size() - 1}});
  base_["scenes"] = Json::array({{{"nodes", Json::array({nodes.size() - 1})}}});
  base_["scene"] = 0;
  if (bytes) resources_[uri] = std::move(*bytes);
  return *this;
}

GltfBuilder& GltfBuilder::use_extension(const std::string& name) {
  Json& used = base_["extensionsUsed"];
  if (used.is_null()) used = Json::array();
  used.push_back(name);
  return *this;
}

GltfBuilder& GltfBuilder::require_extension(const std::string& name) {
  use_extension(name);
  Json& required = base_["extensionsRequired"];
  if (required.is_null()) required = Json::array();
  required.push_back(name);
  return *this;
}

GltfBuilder& GltfBuilder::resource(const std::string& name, std::string bytes) {
  resources_[name] = std::move(bytes);
  return *this;
}

GltfBuilder& GltfBuilder::patch(const std::string& pointer, Json value) {
  edits_.push_back(
      [pointer, value = std::move(value)](Json& doc) { doc[Json::json_pointer(pointer)] = value; });
  return *this;
}

GltfBuilder& GltfBuilder::mutate(std::function<void(Json&)> fn) {
  edits_.push_back(std::move(fn));
  return *this;
}

Json GltfBuilder::document(bool for_glb) const {
  Json doc = base_;
  if (!materials_.empty()) {
    Json& materials = doc["materials"];
    materials = Json::array();
    for (const auto& m : materials_) materials.push_back(m.json());
  }
  if (has_bin_buffer_) {
    Json& b0 = doc["buffers"][0];
    std::string padded = bin_;
    b0["byteLength"] = padded.empty() ? 1 : padded.size();
    if (padded.empty()) padded.assign(1, '\0');
    if (!for_glb) b0["uri"] = data_uri("application/octet-stream", padded);
  }
  for (const auto& edit : edits_) edit(doc);
  return doc;
}

std::string GltfBuilder::gltf_json() const {
  return document(false).dump();
}

std::string GltfBuilder::glb() const {
  const Json doc = document(true);
  if (!has_bin_buffer_) return make_glb(doc.dump());
  return make_glb(doc.dump(), bin_.empty() ? std::string(1, '\0') : bin_);
}

api::Upload GltfBuilder::upload_gltf() const {
  api::Upload up;
  up.kind = api::Upload::Kind::GltfJson;
  up.document = gltf_json();
  up.resources = resources_;
  return up;
}

api::Upload GltfBuilder::upload_glb() const {
  api::Upload up;
  up.kind = api::Upload::Kind::Glb;
  up.document = glb();
  up.resources = resources_;
  return up;
}

// ---- bytes -----------------------------------------------------------------------------------

std::string base64_encode(const std::string& bytes) {
  return api::base64_encode(bytes);
}

std::string data_uri(const std::string& mime, const std::string& bytes) {
  return "data:" + mime + ";base64," + base64_encode(bytes);
}

std::uint32_t crc32(const std::string& bytes) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (char ch : bytes) c = table[(c ^ std::uint8_t(ch)) & 0xff] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

namespace {

std::string be32(std::uint32_t v) {
  return {char(v >> 24), char((v >> 16) & 0xff), char((v >> 8) & 0xff), char(v & 0xff)};
}

std::string png_chunk(const std::string& type, const std::string& data) {
  return be32(static_cast<std::uint32_t>(data.size())) + type + data + be32(crc32(type + data));
}

std::uint32_t adler32(const std::string& bytes) {
  std::uint32_t a = 1, b = 0;
  for (char ch : bytes) {
    a = (a + std::uint8_t(ch)) % 65521u;
    b = (b + a) % 65521u;
  }
  return (b << 16) | a;
}

// zlib stream of stored (uncompressed) deflate blocks.
std::string zlib_stored(const std::string& raw) {
  std::string out = {char(0x78), char(0x01)};
  std::size_t pos = 0;
  do {
    const std::size_t n = std::min<std::size_t>(65535, raw.size() - pos);
    const bool final = pos + n == raw.size();
    out += char(final ? 1 : 0);
    out += char(n & 0xff);
    out += char(n >> 8);
    out += char(~n & 0xff);
    out += char((~n >> 8) & 0xff);
    out.append(raw, pos, n);
    pos += n;
  } while (pos < raw.size());
  return out + be32(adler32(raw));
}

std::string ihdr(std::uint32_t w, std::uint32_t h) {
  // 8-bit depth, colour type 6 (RGBA), deflate, filter 0, no interlace.
  return png_chunk("IHDR",
                   be32(w) + be32(h) + std::string{char(8), char(6), char(0), char(0), char(0)});
}

const std::string kPngSignature = "\x89PNG\r\n\x1a\n";

}  // namespace

std::string make_png(std::uint32_t w, std::uint32_t h, std::uint8_t r, std::uint8_t g,
                     std::uint8_t b, std::uint8_t a) {
  if (static_cast<std::uint64_t>(w) * h > (1u << 20))
    throw std::invalid_argument("make_png: too big");
  std::string raw;
  for (std::uint32_t y = 0; y < h; ++y) {
    raw += '\0';  // filter: none
    for (std::uint32_t x = 0; x < w; ++x) raw += std::string{char(r), char(g), char(b), char(a)};
  }
  return kPngSignature + ihdr(w, h) + png_chunk("IDAT", zlib_stored(raw)) + png_chunk("IEND", "");
}

std::string make_png_claiming(std::uint32_t w, std::uint32_t h) {
  std::string row(1 + std::size_t(std::min<std::uint32_t>(w, 1024)) * 4, '\0');
  return kPngSignature + ihdr(w, h) + png_chunk("IDAT", zlib_stored(row)) + png_chunk("IEND", "");
}

std::string fake_jpeg() {
  return std::string("\xFF\xD8\xFF\xE0\x00\x10JFIF\x00", 11);
}

std::string le32(std::uint32_t v) {
  return {char(v & 0xff), char((v >> 8) & 0xff), char((v >> 16) & 0xff), char(v >> 24)};
}

std::string make_glb(const std::string& json_text, std::optional<std::string> bin) {
  std::vector<GlbChunk> chunks;
  std::string j = json_text;
  while (j.size() % 4 != 0) j += ' ';
  chunks.push_back({kChunkJson, j, std::nullopt});
  if (bin) {
    std::string b = *bin;
    while (b.size() % 4 != 0) b += '\0';
    chunks.push_back({kChunkBin, b, std::nullopt});
  }
  return make_glb_raw(chunks);
}

std::string make_glb_raw(const std::vector<GlbChunk>& chunks, std::uint32_t version,
                         std::optional<std::uint32_t> total_length, std::uint32_t magic) {
  std::string body;
  for (const auto& c : chunks) {
    body += le32(c.length.value_or(static_cast<std::uint32_t>(c.data.size())));
    body += le32(c.type);
    body += c.data;
  }
  const auto total = total_length.value_or(static_cast<std::uint32_t>(12 + body.size()));
  return le32(magic) + le32(version) + le32(total) + body;
}

}  // namespace swatchd::test
