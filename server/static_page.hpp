// The upload page (GET /): the files of server/static, served from the copies embedded in the
// binary (server/embedded_static.hpp), with their Content-Type, a Content-Security-Policy that
// lets the page load nothing but its own origin, and a strong ETag so that a browser revalidates
// (304) instead of fetching the page again. Design: docs/upload-page.md.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace httplib {
class Server;
}

namespace swatchd::server {

// Every answer of a static file carries this policy: scripts, styles, images and fetches from
// the page's own origin only; no plugins, no framing, no <base>, no form posts elsewhere.
inline constexpr const char* kStaticContentSecurityPolicy =
    "default-src 'self'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'; "
    "object-src 'none'";

struct StaticFile {
  std::string path;  // "/" for index.html, else "/" + the file name
  std::string content_type;
  std::string_view body;
  std::string etag;  // strong and quoted: "\"<16 hex digits of FNV-1a 64>\""
};

// Every embedded file; index.html is served at "/".
const std::vector<StaticFile>& static_files();
// The file served at `path`, or nullptr.
const StaticFile* find_static_file(std::string_view path);

// The Content-Type of a file name by its extension ("app.js" -> "text/javascript;
// charset=utf-8"); application/octet-stream for an unknown one.
std::string static_content_type(std::string_view file_name);

struct StaticAnswer {
  int status = 200;  // 200, or 304 when If-None-Match matched
  std::vector<std::pair<std::string, std::string>> headers;
  std::string_view body;  // empty for a 304
};
StaticAnswer answer_static(const StaticFile& file, std::string_view if_none_match);

// Registers GET (and so HEAD) for every static file.
void add_static_routes(httplib::Server& server);

}  // namespace swatchd::server
