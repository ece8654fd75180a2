#include "server/oiio_codecs.hpp"

#include <dlfcn.h>
#include <sys/resource.h>
#include <unistd.h>

namespace swatchd::server {
namespace {

struct Loaded {
  const OiioCodecs* codecs = nullptr;
  std::string error;
};

Loaded load() {
  Loaded r;
  // RTLD_LOCAL: the module's copies of our code (api/, its own helpers) stay its own.
  void* handle = ::dlopen(kOiioModuleName, RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = ::dlerror();
    r.error = std::string("the image codecs module could not be loaded: ") + (why ? why : "");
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

std::thread preload_oiio_codecs() {
  return std::thread([] {
    // At the lowest priority (Linux nices threads one by one): the workers starting at the
    // same time come first.
    (void)::setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), 19);
    (void)loaded();
  });
}

}  // namespace swatchd::server
