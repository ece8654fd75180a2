#include "server/static_page.hpp"

#include <httplib.h>

#include <cstdint>
#include <cstdio>

#include "server/embedded_static.hpp"
#include "server/etag.hpp"

namespace swatchd::server {
namespace {

std::string fnv1a_etag(std::string_view bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char text[24];
  std::snprintf(text, sizeof text, "\"%016llx\"", static_cast<unsigned long long>(h));
  return text;
}

bool ends_with(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

}  // namespace

std::string static_content_type(std::string_view name) {
  if (ends_with(name, ".html")) return "text/html; charset=utf-8";
  if (ends_with(name, ".js")) return "text/javascript; charset=utf-8";
  if (ends_with(name, ".css")) return "text/css; charset=utf-8";
  if (ends_with(name, ".svg")) return "image/svg+xml";
  if (ends_with(name, ".png")) return "image/png";
  return "application/octet-stream";
}

const std::vector<StaticFile>& static_files() {
  static const std::vector<StaticFile> files = [] {
    std::vector<StaticFile> out;
    for (const EmbeddedFile& f : embedded_static_files()) {
      const std::string_view name(f.name);
      const std::string_view body(f.data, f.size);
      out.push_back({name == "index.html" ? "/" : "/" + std::string(name),
                     static_content_type(name), body, fnv1a_etag(body)});
    }
    return out;
  }();
  return files;
}

const StaticFile* find_static_file(std::string_view path) {
  for (const StaticFile& f : static_files()) {
    if (f.path == path) return &f;
  }
  return nullptr;
}

StaticAnswer answer_static(const StaticFile& file, std::string_view if_none_match) {
  StaticAnswer a;
  // no-cache: the URLs carry no version, so a browser must revalidate (a cheap 304) rather than
  // run yesterday's app.js against today's API.
  a.headers = {{"ETag", file.etag},
               {"Cache-Control", "no-cache"},
               {"Content-Security-Policy", kStaticContentSecurityPolicy},
               {"X-Content-Type-Options", "nosniff"},
               {"Referrer-Policy", "no-referrer"}};
  if (!if_none_match.empty() && if_none_match_matches(if_none_match, file.etag)) {
    a.status = 304;
    return a;
  }
  a.status = 200;
  a.headers.emplace_back("Content-Type", file.content_type);
  a.body = file.body;
  return a;
}

void add_static_routes(httplib::Server& server) {
  for (const StaticFile& file : static_files()) {
    // httplib matches a route's pattern as a regex: escape the dots.
    std::string pattern;
    for (char c : file.path) {
      if (c == '.') pattern += '\\';
      pattern += c;
    }
    server.Get(pattern, [&file](const httplib::Request& req, httplib::Response& res) {
      const StaticAnswer a = answer_static(file, req.get_header_value("If-None-Match"));
      res.status = a.status;
      for (const auto& [name, value] : a.headers) res.set_header(name, value);
      if (a.status == 200) res.body.assign(a.body.data(), a.body.size());
    });
  }
}

}  // namespace swatchd::server
