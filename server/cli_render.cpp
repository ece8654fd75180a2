#include "server/cli_render.hpp"

#include <cctype>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "api/percent_encoding.hpp"

namespace swatchd::cli {
namespace {

namespace fs = std::filesystem;

bool read_file(const fs::path& p, std::string& out) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  out = ss.str();
  return true;
}

bool write_file(const fs::path& p, const std::string& data) {
  std::ofstream o(p, std::ios::binary);
  o << data;
  return bool(o);
}

// The upload the CLI builds from a local file: a .gltf brings the files its uris name from its
// own folder (the loader still rejects any uri that would leave it).
api::Upload upload_from_file(const fs::path& path, const std::string& bytes) {
  api::Upload up;
  up.kind = api::sniff_upload_kind(bytes);
  up.document = bytes;
  if (up.kind != api::Upload::Kind::GltfJson) return up;
  auto json = nlohmann::json::parse(bytes, nullptr, false);
  if (!json.is_object()) return up;
  for (const char* array : {"buffers", "images"}) {
    if (!json.contains(array) || !json[array].is_array()) continue;
    for (const auto& item : json[array]) {
      if (!item.is_object() || !item.contains("uri") || !item["uri"].is_string()) continue;
      const std::string uri = item["uri"].get<std::string>();
      if (uri.rfind("data:", 0) == 0) continue;
      // A broken escape is left to the loader, which refuses the uri.
      const auto decoded = api::percent_decode(uri);
      if (!decoded) continue;
      const std::string& name = *decoded;
      if (name.find("..") != std::string::npos || fs::path(name).is_absolute()) continue;
      std::string data;
      if (read_file(path.parent_path() / name, data)) up.resources[name] = std::move(data);
    }
  }
  return up;
}

std::string safe_stem(const fs::path& p) {
  std::string s = p.stem().string();
  for (char& c : s)
    if (!std::isalnum((unsigned char)c) && c != '-' && c != '_') c = '_';
  return s;
}

// Renders one file and writes its swatches and sheet; returns the number of failures.
int render_file(server::SwatchService& service, const RenderConfig& config, const std::string& file,
                const std::optional<std::string>& env_bytes) {
  std::string bytes;
  if (!read_file(file, bytes)) {
    std::cerr << "swatchd: cannot read " << file << "\n";
    return 1;
  }
  server::SwatchRequest req{upload_from_file(file, bytes), config.params, env_bytes};
  auto r = service.render(req);
  if (!r) {
    std::cerr << file << ": ";
    print_error(std::cerr, r.error());
    return 1;
  }
  int failures = 0;
  const std::string ext = r->options.format == api::Format::Png ? ".png" : ".exr";
  const std::string stem = safe_stem(file);
  for (std::size_t i = 0; i < r->plan.swatches.size(); ++i) {
    const auto& s = r->plan.swatches[i];
    char ior[32];
    std::snprintf(ior, sizeof ior, "%g", s.ior);
    auto img = service.encode_swatch(*r, i);
    if (!img) {
      print_error(std::cerr, img.error());
      ++failures;
      continue;
    }
    const fs::path p =
        config.out_dir / (stem + "_m" + std::to_string(s.material) + "_ior" + ior + ext);
    if (!write_file(p, *img)) ++failures;
    for (const auto& w : s.warnings)
      std::cerr << p.string() << ": warning " << w.code << ": " << w.detail << "\n";
  }
  for (const auto& w : r->asset.warnings)
    std::cerr << file << ": warning " << w.code << ": " << w.detail << "\n";
  auto sheet = service.encode_sheet(*r);
  if (!sheet) {
    print_error(std::cerr, sheet.error());
    return failures + 1;
  }
  const fs::path sp = config.out_dir / (stem + "_sheet" + ext);
  if (!write_file(sp, *sheet)) ++failures;
  std::printf("%s: %d materials x %d IORs -> %s (render %.1f ms, %d dispatches)\n", file.c_str(),
              r->plan.rows, r->plan.columns, sp.string().c_str(), r->timings.render_ms,
              r->images.dispatches);
  return failures;
}

}  // namespace

int run_render(const RenderConfig& config) {
  std::optional<std::string> env_bytes;
  if (config.env_file) {
    std::string b;
    if (!read_file(*config.env_file, b)) {
      std::cerr << "swatchd: cannot read " << *config.env_file << "\n";
      return 1;
    }
    env_bytes = std::move(b);
  }
  auto renderer = compute::create_vulkan_renderer(config.renderer);
  if (!renderer) {
    print_error(std::cerr, renderer.error());
    return 1;
  }
  server::SwatchService service(**renderer, config.service);
  std::error_code ec;
  fs::create_directories(config.out_dir, ec);
  int failures = 0;
  for (const auto& file : config.files) failures += render_file(service, config, file, env_bytes);
  return failures ? 1 : 0;
}

}  // namespace swatchd::cli
