// The only translation unit that compiles tinygltf (TINYGLTF_IMPLEMENTATION), see
// gltf_tinygltf.hpp for what it is given and why it cannot touch the disk or decode an image.
#include "api/gltf_tinygltf.hpp"

#include <climits>
#include <fstream>  // tinygltf 2.7.0 needs it even with TINYGLTF_NO_FS (its unused writer)
#include <map>
#include <new>

#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE        // no decoder linked in: nothing to decode with (T6, T7)
#define TINYGLTF_NO_STB_IMAGE_WRITE  // the service never writes glTF
#define TINYGLTF_NO_EXTERNAL_IMAGE   // image uris are resolved by gltf_upload.cpp, not here (T1)
#define TINYGLTF_NO_FS               // the default disk callbacks are not compiled at all (T1)
#define TINYGLTF_USE_CPP14           // generic lambdas instead of std::function in ForEachInArray
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wpedantic"
#endif
#include <tiny_gltf.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace swatchd::api::gltf_detail {
namespace {

struct FsTable {
  std::map<std::string, std::string_view, std::less<>> files;  // internal key -> bytes
};

// tinygltf joins "" and "." with the uri; only the bare internal keys are ever served.
std::string_view strip_dot_slash(std::string_view path) {
  if (path.substr(0, 2) == "./") path.remove_prefix(2);
  return path;
}

bool fs_exists(const std::string& path, void* user) {
  const auto* table = static_cast<const FsTable*>(user);
  return table != nullptr && table->files.count(strip_dot_slash(path)) != 0;
}

std::string fs_expand(const std::string& path, void*) {
  return path;
}  // no ~, no $VAR

bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& path,
             void* user) {
  const auto* table = static_cast<const FsTable*>(user);
  if (table == nullptr || out == nullptr) return false;
  auto it = table->files.find(strip_dot_slash(path));
  if (it == table->files.end()) {
    if (err) *err = "not in the upload";
    return false;
  }
  out->assign(it->second.begin(), it->second.end());
  return true;
}

bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err = "writing is disabled";
  return false;
}

struct ImageCapture {
  std::vector<TinyImage>* images = nullptr;
};

// Called by tinygltf only for bufferView images (uri images are never loaded with
// TINYGLTF_NO_EXTERNAL_IMAGE, and data: uris never reach tinygltf). Copies, never decodes.
bool stub_image_loader(tinygltf::Image*, const int image_idx, std::string* err, std::string*, int,
                       int, const unsigned char* bytes, int size, void* user) {
  auto* capture = static_cast<ImageCapture*>(user);
  if (capture == nullptr || capture->images == nullptr || image_idx < 0 || size < 0) {
    if (err) *err += "image loader misuse\n";
    return false;
  }
  auto& images = *capture->images;
  if (images.size() <= static_cast<std::size_t>(image_idx)) images.resize(image_idx + 1u);
  TinyImage& image = images[static_cast<std::size_t>(image_idx)];
  image.from_buffer_view = true;
  if (size > 0 && bytes != nullptr)
    image.bytes.assign(reinterpret_cast<const char*>(bytes), static_cast<std::size_t>(size));
  return true;
}

}  // namespace

std::string buffer_key(std::size_t index) {
  return "swatchd-buffer-" + std::to_string(index);
}

std::string sanitize_text(std::string_view text, std::size_t max) {
  std::string out;
  for (char c : text) {
    if (c == '\n' || c == '\r') break;
    if (out.size() >= max) {
      out += "...";
      break;
    }
    const auto u = static_cast<unsigned char>(c);
    out += (u >= 0x20 && u < 0x7f) ? c : '?';
  }
  return out;
}

TinyResult run_tinygltf(const std::string& reduced_json,
                        const std::vector<std::string_view>& buffers) {
  TinyResult result;
  if (reduced_json.size() > UINT_MAX) {
    result.error = "document too large for the parser";
    return result;
  }
  try {
    FsTable table;
    for (std::size_t i = 0; i < buffers.size(); ++i) table.files.emplace(buffer_key(i), buffers[i]);

    std::vector<TinyImage> images;
    ImageCapture capture{&images};

    tinygltf::TinyGLTF loader;  // fresh per call: no state shared between uploads (T5)
    tinygltf::FsCallbacks fs{};
    fs.FileExists = &fs_exists;
    fs.ExpandFilePath = &fs_expand;
    fs.ReadWholeFile = &fs_read;
    fs.WriteWholeFile = &fs_write;
    fs.user_data = &table;
    loader.SetFsCallbacks(fs);
    loader.SetImageLoader(&stub_image_loader, &capture);
    loader.SetStoreOriginalJSONForExtrasAndExtensions(false);

    tinygltf::Model model;
    std::string err, warn;
    const bool ok = loader.LoadASCIIFromString(&model, &err, &warn, reduced_json.data(),
                                               static_cast<unsigned int>(reduced_json.size()),
                                               /*base_dir=*/"", tinygltf::REQUIRE_VERSION);
    if (!ok) {
      // err may quote upload-controlled text (names); never paths, since no uploader uri is in
      // the reduced document. Keep it short and printable anyway.
      result.error = sanitize_text(err.empty() ? std::string("rejected") : err);
      return result;
    }
    result.ok = true;
    result.materials = model.materials.size();
    result.textures = model.textures.size();
    result.samplers = model.samplers.size();
    images.resize(model.images.size());
    result.images = std::move(images);
  } catch (const std::bad_alloc&) {
    result = TinyResult{};
    result.error = "out of memory while parsing";
  } catch (...) {
    result = TinyResult{};
    result.error = "the parser raised an exception";
  }
  return result;
}

}  // namespace swatchd::api::gltf_detail
