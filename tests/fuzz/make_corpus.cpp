// Seed corpus generator: writes tests/fuzz/corpus/<target>/<name> for every fuzz target, built
// from the project's own fixtures (tests/support/gltf_fixtures: glTF, GLB, PNG, raw GLB chunks)
// and OIIO's writers (HDR, EXR, PNG, JPEG, as the service links them), never from third-party
// assets. Deterministic: the fuzz_corpus_is_generated test regenerates into a temporary directory
// and compares.
//
//   fuzz_make_corpus OUT_DIR     (tests/fuzz/run.sh corpus writes tests/fuzz/corpus)
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "tests/support/gltf_fixtures.hpp"

namespace fs = std::filesystem;
namespace fx = swatchd::test;
using fx::Json;

namespace {

using Seeds = std::map<std::string, std::string>;  // file name -> bytes

// The glTF documents every glTF-shaped target starts from: one per feature the loader reads.
std::map<std::string, fx::GltfBuilder> documents() {
  std::map<std::string, fx::GltfBuilder> docs;
  docs["red"].material("red").base_color(1, 0, 0, 1).roughness(0.4).metallic(0.1);
  {
    auto& b = docs["extensions"];
    b.material("ior").ior(1.33);
    b.material("specular").specular(0.5).specular_color(1, 0.5, 0.2);
    b.material("unlit").unlit();
    b.material("glossy").spec_gloss({{"diffuseFactor", {1, 1, 1, 1}}, {"glossinessFactor", 0.5}});
    b.material("glass").transmission(1).extension(
        "KHR_materials_volume", {{"thicknessFactor", 0.5}, {"attenuationDistance", 2.0}});
    b.material("emissive").emissive(1, 1, 0).emissive_strength(4);
    b.material("coat").extension("KHR_materials_clearcoat",
                                 {{"clearcoatFactor", 1}, {"clearcoatRoughnessFactor", 0.2}});
    b.material("sheen").extension("KHR_materials_sheen",
                                  {{"sheenColorFactor", {1, 0, 1}}, {"sheenRoughnessFactor", 0.5}});
    b.material("film").extension("KHR_materials_iridescence",
                                 {{"iridescenceFactor", 1}, {"iridescenceIor", 1.3}});
    b.material("prism").transmission(1).extension("KHR_materials_dispersion", {{"dispersion", 1}});
    for (const char* e : {"KHR_materials_ior", "KHR_materials_specular", "KHR_materials_unlit"})
      b.use_extension(e);
  }
  {
    auto& b = docs["textures"];
    const int embedded = b.image_embedded(fx::make_png(2, 2, 0, 255, 0, 255));
    const int data = b.image_data_uri(fx::make_png(1, 1));
    const int external = b.image_external("textures/a.png", fx::make_png(2, 2, 10, 200, 30, 255));
    const int jpeg = b.image_external("textures/b.jpg", fx::fake_jpeg(), "image/jpeg");
    const int missing = b.image_external("textures/missing.png", std::nullopt);
    const int sampler = b.sampler({{"magFilter", 9728}, {"minFilter", 9986}, {"wrapS", 33071}});
    b.material("embedded").base_color_texture(b.texture(embedded, sampler));
    b.material("data").metallic_roughness_texture(b.texture(data)).normal_texture(b.texture(data));
    b.material("external").occlusion_texture(b.texture(external)).emissive_texture(b.texture(jpeg));
    b.material("missing").base_color_texture(b.texture(missing));
  }
  docs["mesh_buffer"].material("m").base_color(0.2, 0.4, 0.6);
  docs["mesh_buffer"].mesh_with_external_buffer("buffer.bin", 64, std::string(64, '\0'));
  docs["hostile_uris"].materials(1);
  for (const char* uri : {"/etc/passwd", "../secret", "%2e%2e%2fsecret", "file:///etc/passwd"})
    docs["hostile_uris"].raw_buffer({{"uri", uri}, {"byteLength", 4}});
  docs["required_unknown"].materials(2).require_extension("EXT_unknown_look");
  docs["many_materials"].materials(40);
  return docs;
}

// JSON nested `depth` arrays deep inside a material's extras (the depth pre-scan, T2).
std::string nested(int depth) {
  std::string inner(depth, '[');
  inner += std::string(depth, ']');
  return R"({"asset":{"version":"2.0"},"materials":[{"extras":)" + inner + "}]}";
}

Seeds gltf_json_seeds() {
  Seeds s;
  for (auto& [name, b] : documents()) s[name + ".gltf"] = b.gltf_json();
  s["depth_60.gltf"] = nested(60);
  s["depth_70.gltf"] = nested(70);
  s["not_json.gltf"] = "{\"asset\": {\"version\": \"2.0\"";
  return s;
}

Seeds glb_seeds() {
  Seeds s;
  for (auto& [name, b] : documents()) s[name + ".glb"] = b.glb();
  const std::string json = documents()["red"].document(true).dump();
  s["bin_chunk_short.glb"] =
      fx::make_glb_raw({{fx::kChunkJson, json}, {fx::kChunkBin, std::string(8, '\0'), 64}});
  s["length_too_large.glb"] = fx::make_glb_raw({{fx::kChunkJson, json}}, 2, 1u << 30);
  s["version_1.glb"] = fx::make_glb_raw({{fx::kChunkJson, json}}, 1);
  s["no_json_chunk.glb"] = fx::make_glb_raw({{fx::kChunkBin, std::string(16, '\0')}});
  // A header whose length promises a chunk header that never comes.
  s["header_only.glb"] = fx::make_glb_raw({}, 2, 20);
  return s;
}

// One multipart/form-data body, parts in order, boundary as multipart_fuzz.cpp fixes it.
struct Part {
  std::string name, filename, type, bytes;
};
std::string multipart_body(const std::vector<Part>& parts) {
  const std::string dash = "--swatchd-fuzz-boundary";
  std::string body;
  for (const auto& p : parts) {
    body += dash + "\r\nContent-Disposition: form-data; name=\"" + p.name + "\"";
    if (!p.filename.empty()) body += "; filename=\"" + p.filename + "\"";
    body += "\r\nContent-Type: " + p.type + "\r\n\r\n" + p.bytes + "\r\n";
  }
  return body + dash + "--\r\n";
}

std::string tiny_hdr();

Seeds multipart_seeds() {
  Seeds s;
  auto docs = documents();
  for (auto& [name, b] : docs) {
    const swatchd::api::Upload up = b.upload_gltf();
    std::vector<Part> parts = {{"gltf", name + ".gltf", "model/gltf+json", up.document}};
    for (const auto& [uri, bytes] : up.resources)
      parts.push_back({"resource", uri, "application/octet-stream", bytes});
    s[name + ".multipart"] = multipart_body(parts);
  }
  s["glb_part.multipart"] =
      multipart_body({{"gltf", "red.glb", "model/gltf-binary", docs["red"].glb()}});
  s["environment_part.multipart"] =
      multipart_body({{"gltf", "red.gltf", "model/gltf+json", docs["red"].gltf_json()},
                      {"environment", "sky.hdr", "image/vnd.radiance", tiny_hdr()}});
  s["no_gltf_part.multipart"] =
      multipart_body({{"texture", "a.png", "image/png", fx::make_png(1, 1)}});
  s["unterminated.multipart"] =
      "--swatchd-fuzz-boundary\r\nContent-Disposition: form-data; "
      "name=\"gltf\"\r\n\r\n{\"asset\":";
  return s;
}

Seeds options_seeds() {
  const std::vector<std::string> queries = {
      "&",
      "ior=1.5",
      "ior=1.0,1.33,0,material,1e30&size=64",
      "material=0,red,2&strict=true",
      "size=2048&format=exr&layout=json",
      "environment=studio&background=checker",
      "background=%23ff8000&tonemap=aces",
      "background=pattern&tonemap=none&model=gltf",
      "background=transparent&format=png",
      "quality=preview",
      "quality=reference&integrator=monte-carlo&samples=64&aa=2&bounces=4",
      "env_width=256&prefilter_samples=32&specular_levels=5&precision=fp64&seed=7",
      "lighting=draft&transmission_samples=8",
      "ior=NaN&ior=2",
      "size=1.5&iors=1.5",
      "material=%ZZ",
      "a+b=c+d&&=&x",
  };
  Seeds s;
  for (std::size_t i = 0; i < queries.size(); ++i) s["query_" + std::to_string(i)] = queries[i];
  return s;
}

// Encoded with OIIO into memory (the writers the service itself links).
std::string encode(const char* name, const OIIO::ImageSpec& spec, OIIO::TypeDesc type,
                   const void* pixels) {
  std::vector<unsigned char> bytes;
  OIIO::Filesystem::IOVecOutput proxy(bytes);
  auto out = OIIO::ImageOutput::create(name, &proxy);
  if (!out || !out->open(name, spec) || !out->write_image(type, pixels) || !out->close()) {
    std::fprintf(stderr, "make_corpus: encoding %s failed\n", name);
    std::exit(1);
  }
  return std::string(bytes.begin(), bytes.end());
}

std::vector<float> gradient(int w, int h, int channels) {
  std::vector<float> px(std::size_t(w) * h * channels);
  for (std::size_t i = 0; i < px.size(); ++i) px[i] = float(i % 17) / 16.0f;
  return px;
}

std::string tiny_hdr() {
  const auto px = gradient(8, 4, 3);
  return encode("env.hdr", OIIO::ImageSpec(8, 4, 3, OIIO::TypeDesc::FLOAT), OIIO::TypeDesc::FLOAT,
                px.data());
}

Seeds environment_seeds() {
  Seeds s;
  s["tiny.hdr"] = tiny_hdr();
  // As server::encode_exr writes it, with a fixed capture date (OIIO stamps the current time).
  const auto rgba = gradient(8, 4, 4);
  OIIO::ImageSpec spec(8, 4, 4, OIIO::TypeDesc::HALF);
  spec.attribute("compression", "zip");
  spec.attribute("DateTime", "2000:01:01 00:00:00");
  const std::string exr = encode("env.exr", spec, OIIO::TypeDesc::FLOAT, rgba.data());
  s["tiny.exr"] = exr;
  s["truncated.hdr"] = s["tiny.hdr"].substr(0, s["tiny.hdr"].size() / 2);
  s["truncated.exr"] = exr.substr(0, exr.size() / 2);
  s["rgbe_magic_only.hdr"] = "#?RGBE\n\n-Y 4 +X 8\n";
  return s;
}

Seeds texture_seeds() {
  Seeds s;
  s["rgba_2x2.png"] = fx::make_png(2, 2);
  s["claims_16384.png"] = fx::make_png_claiming(16384, 16384);
  s["claims_300x1.png"] = fx::make_png_claiming(300, 1);
  s["jpeg_magic_only.jpg"] = fx::fake_jpeg();
  for (int channels : {1, 2, 3}) {
    const auto px = gradient(5, 3, channels);
    s["channels_" + std::to_string(channels) + ".png"] =
        encode("t.png", OIIO::ImageSpec(5, 3, channels, OIIO::TypeDesc::UINT8),
               OIIO::TypeDesc::FLOAT, px.data());
  }
  const auto px = gradient(6, 4, 4);
  s["rgba16.png"] = encode("t.png", OIIO::ImageSpec(6, 4, 4, OIIO::TypeDesc::UINT16),
                           OIIO::TypeDesc::FLOAT, px.data());
  const auto rgb = gradient(16, 8, 3);
  s["rgb.jpg"] = encode("t.jpg", OIIO::ImageSpec(16, 8, 3, OIIO::TypeDesc::UINT8),
                        OIIO::TypeDesc::FLOAT, rgb.data());
  return s;
}

void write(const fs::path& dir, const Seeds& seeds) {
  fs::create_directories(dir);
  for (const auto& [name, bytes] : seeds) {
    std::ofstream out(dir / name, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) {
      std::fprintf(stderr, "make_corpus: cannot write %s\n", (dir / name).c_str());
      std::exit(1);
    }
  }
  std::printf("make_corpus: %zu seeds in %s\n", seeds.size(), dir.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_corpus OUT_DIR\n");
    return 2;
  }
  const fs::path out(argv[1]);
  write(out / "gltf_json", gltf_json_seeds());
  write(out / "glb", glb_seeds());
  write(out / "multipart", multipart_seeds());
  write(out / "options", options_seeds());
  write(out / "environment", environment_seeds());
  write(out / "texture", texture_seeds());
  return 0;
}
