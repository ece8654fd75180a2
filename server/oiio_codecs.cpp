#include "server/oiio_codecs.hpp"

#include <dlfcn.h>

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace swatchd::server {
namespace {

// The folders dlopen searches for the executable itself (LD_LIBRARY_PATH, its run path with
// $ORIGIN resolved, the system's), as the loader reports them. dlopen searches the run path of its
// caller, and a sanitizer that intercepts dlopen (gcc's TSan) becomes that caller, so the module
// is also looked for in these folders, by absolute path.
std::vector<std::filesystem::path> executable_search_path() {
  std::vector<std::filesystem::path> dirs;
  void* self = ::dlopen(nullptr, RTLD_NOW);
  Dl_serinfo size{};
  if (!self || ::dlinfo(self, RTLD_DI_SERINFOSIZE, &size) != 0 || size.dls_size == 0) return dirs;
  std::vector<std::max_align_t> buffer(size.dls_size / sizeof(std::max_align_t) + 1);
  auto* info = reinterpret_cast<Dl_serinfo*>(buffer.data());
  *info = size;
  if (::dlinfo(self, RTLD_DI_SERINFO, info) != 0) return dirs;
  for (unsigned i = 0; i < info->dls_cnt; ++i)
    if (info->dls_serpath[i].dls_name && *info->dls_serpath[i].dls_name)
      dirs.emplace_back(info->dls_serpath[i].dls_name);
  return dirs;
}

// The module's handle, or nullptr and in `why` dlerror's reason for the load by name.
void* open_module(std::string& why) {
  // RTLD_LOCAL: the module's copies of our code (api/, its own helpers) stay its own.
  if (void* handle = ::dlopen(kOiioModuleName, RTLD_NOW | RTLD_LOCAL)) return handle;
  const char* reason = ::dlerror();
  why = reason ? reason : "";
  for (const std::filesystem::path& dir : executable_search_path()) {
    std::error_code ec;
    const std::filesystem::path file = dir / kOiioModuleName;
    if (std::filesystem::is_regular_file(file, ec))
      if (void* handle = ::dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL)) return handle;
  }
  return nullptr;
}

struct Loaded {
  const OiioCodecs* codecs = nullptr;
  std::string error;
};

Loaded load() {
  Loaded r;
  std::string why;
  void* handle = open_module(why);
  if (!handle) {
    r.error = "the image codecs module could not be loaded: " + why;
    return r;
  }
  using Entry = const OiioCodecs* (*)();
  auto entry = reinterpret_cast<Entry>(::dlsym(handle, kOiioCodecsSymbol));
  const OiioCodecs* codecs = entry ? entry() : nullptr;
  if (!codecs || codecs->version != kOiioCodecsVersion) {
    r.error = std::string(kOiioModuleName) + " is not this build's (no " + kOiioCodecsSymbol +
              " of version " + std::to_string(kOiioCodecsVersion) + ")";
    return r;  // the handle stays open: unloading a library that ran constructors is not safe
  }
  r.codecs = codecs;
  return r;
}

const Loaded& loaded() {
  static const Loaded once = load();  // thread-safe initialisation
  return once;
}

}  // namespace

api::Expected<const OiioCodecs*> oiio_codecs() {
  const Loaded& l = loaded();
  if (!l.codecs) return api::make_error(api::ErrorCode::Internal, l.error);
  return l.codecs;
}

std::thread preload_oiio_codecs(std::function<bool()> ready, const std::atomic<bool>& stop) {
  return std::thread([ready = std::move(ready), &stop] {
    while (!stop.load() && !ready()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (!stop.load()) (void)loaded();
  });
}

}  // namespace swatchd::server
