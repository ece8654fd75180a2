// The files of server/static (the upload page), embedded at build time by
// cmake/embed_static.cmake.
#pragma once

#include <cstddef>
#include <vector>

namespace swatchd::server {

struct EmbeddedFile {
  const char* name;  // file name, e.g. "index.html"
  const char* data;  // its bytes (followed by a NUL that is not counted)
  std::size_t size;
};

const std::vector<EmbeddedFile>& embedded_static_files();

}  // namespace swatchd::server
