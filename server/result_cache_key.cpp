#include "server/result_cache_key.hpp"

#include <openssl/evp.h>

#include <charconv>
#include <fstream>
#include <vector>

namespace swatchd::server {
namespace {

std::string number(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string quality_line(const api::Quality& q) {
  return "quality=" + q.preset + " integrator=" + std::to_string(int(q.integrator)) +
         " lighting=" + std::to_string(int(q.lighting)) + " samples=" + std::to_string(q.samples) +
         " aa=" + std::to_string(q.aa) + " env_width=" + std::to_string(q.env_width) +
         " prefilter_samples=" + std::to_string(q.prefilter_samples) +
         " specular_levels=" + std::to_string(q.specular_levels) +
         " irradiance_width=" + std::to_string(q.irradiance_width) +
         " precision=" + std::to_string(int(q.precision)) +
         " bounces=" + std::to_string(q.bounces) +
         " transmission_samples=" + std::to_string(q.transmission_samples) +
         " target_error=" + number(q.target_error) + " seed=" + std::to_string(q.seed) + "\n";
}

std::string executable_hash() {
  std::ifstream in("/proc/self/exe", std::ios::binary);
  if (!in) return "unknown";
  Sha256 h;
  std::vector<char> buf(1 << 16);
  while (in.read(buf.data(), static_cast<std::streamsize>(buf.size())) || in.gcount() > 0)
    h.update(std::string_view(buf.data(), static_cast<std::size_t>(in.gcount())));
  return h.hex();
}

}  // namespace

Sha256::Sha256() : ctx_(EVP_MD_CTX_new()) {
  EVP_DigestInit_ex(static_cast<EVP_MD_CTX*>(ctx_), EVP_sha256(), nullptr);
}
Sha256::~Sha256() {
  EVP_MD_CTX_free(static_cast<EVP_MD_CTX*>(ctx_));
}
void Sha256::update(std::string_view bytes) {
  EVP_DigestUpdate(static_cast<EVP_MD_CTX*>(ctx_), bytes.data(), bytes.size());
}
void Sha256::field(std::string_view bytes) {
  update(std::to_string(bytes.size()) + ":");
  update(bytes);
}
std::string Sha256::hex() {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  EVP_DigestFinal_ex(static_cast<EVP_MD_CTX*>(ctx_), md, &n);
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out;
  for (unsigned int i = 0; i < n; ++i) {
    out += kDigits[md[i] >> 4];
    out += kDigits[md[i] & 15];
  }
  return out;
}

std::string sha256_hex(std::string_view bytes) {
  Sha256 h;
  h.update(bytes);
  return h.hex();
}

std::string normalized_options(const api::SwatchOptions& o) {
  std::string out = "ior=";
  for (const auto& i : o.iors) out += (i.from_material ? "material" : number(i.value)) + ",";
  out += "\nmaterial=";
  for (const auto& m : o.materials)
    out += m.index ? "#" + std::to_string(*m.index) + ","
                   : std::to_string(m.name.size()) + ":" + m.name + ",";
  out += "\nsize=" + std::to_string(o.size) + "\nenvironment=" + o.environment +
         "\nenvironment_rotation=" + number(o.environment_rotation) +
         "\nbackground=" + api::to_string(o.background) + "\ntonemap=" + api::to_string(o.tonemap) +
         "\nformat=" + api::to_string(o.format) +
         "\npng_compression=" + std::to_string(o.png_compression) +
         "\nwebp_quality=" + std::to_string(o.webp_quality) +
         "\njpeg_quality=" + std::to_string(o.jpeg_quality) +
         "\navif_quality=" + std::to_string(o.avif_quality) +
         "\nlayout=" + api::to_string(o.layout) + "\nmodel=" + api::to_string(o.model) +
         "\nstrict=" + (o.strict ? "true" : "false") + "\n";
  return out + quality_line(o.quality);
}

std::string renderer_version(const compute::DeviceInfo& device) {
  static const std::string build = executable_hash();
  return std::string("swatchd ") + SWATCHD_VERSION + "; " + device.device_name + "; " +
         device.driver_name + " " + device.driver_info + "; build " + build;
}

std::string result_key(const SwatchRequest& request, const api::SwatchOptions& options,
                       std::string_view renderer_version, std::string_view environment_identity) {
  Sha256 h;
  h.field("swatchd result key 1");
  h.field(renderer_version);
  h.field(normalized_options(options));
  h.field(environment_identity);
  h.field(request.upload.kind == api::Upload::Kind::Glb ? "glb" : "gltf");
  h.field(request.upload.document);
  h.field(std::to_string(request.upload.resources.size()));
  for (const auto& [name, bytes] : request.upload.resources) {  // a map: in name order
    h.field(name);
    h.field(bytes);
  }
  h.field(request.environment_bytes ? "environment" : "no environment");
  if (request.environment_bytes) h.field(*request.environment_bytes);
  return h.hex();
}

}  // namespace swatchd::server
