#include "server/routes.hpp"

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "server/guards.hpp"
#include "server/job_routes.hpp"
#include "server/multipart.hpp"
#include "server/observer.hpp"
#include "server/output_format.hpp"
#include "server/query.hpp"
#include "server/static_page.hpp"

namespace swatchd::server {
namespace {

using api::ErrorCode;
using httplib::Request;
using httplib::Response;

constexpr std::string_view kIdSegment = "/{id}";

// Calls f with each method of the route's allow list ("GET, HEAD" -> "GET", "HEAD").
template <typename F>
void for_each_method(const Route& route, F&& f) {
  std::string_view list = route.allow;
  while (!list.empty()) {
    const std::size_t comma = std::min(list.find(','), list.size());
    f(list.substr(0, comma));
    list.remove_prefix(std::min(comma + 1, list.size()));
    while (!list.empty() && list.front() == ' ') list.remove_prefix(1);
  }
}

constexpr const char* kAcceptedTypes = "model/gltf-binary, model/gltf+json, multipart/form-data";

Problem read_failure(const Response& res, std::size_t body_limit) {
  if (res.status == 413) return problem_for_status(413, body_limit);
  return problem_from_error(api::make_error(
      ErrorCode::MalformedUpload,
      "the request body could not be read: the connection closed or timed out before "
      "Content-Length bytes arrived, or the multipart body is malformed"));
}

// The body of POST /v1/swatches into request.upload (and the environment part); a problem when
// it cannot be read or is not an accepted media type.
std::optional<Problem> read_upload(const Request& req, const httplib::ContentReader& reader,
                                   Response& res, const api::Limits& limits,
                                   SwatchRequest& request) {
  const std::string type = media_type(req.get_header_value("Content-Type"));
  const std::size_t limit = limits.max_body_bytes;
  if (type == "model/gltf-binary" || type == "model/gltf+json") {
    request.upload.kind =
        type == "model/gltf-binary" ? api::Upload::Kind::Glb : api::Upload::Kind::GltfJson;
    std::string& body = request.upload.document;
    const auto declared = req.get_header_value<std::uint64_t>("Content-Length");
    body.reserve(static_cast<std::size_t>(std::min<std::uint64_t>(declared, limit)));
    const bool ok = reader([&](const char* data, std::size_t size) {
      if (body.size() + size > limit) return false;
      body.append(data, size);
      return true;
    });
    if (!ok) return read_failure(res, limit);
    return std::nullopt;
  }
  if (type == "multipart/form-data" && !req.is_multipart_form_data()) {
    // httplib only runs its multipart parser for the lower-case spelling.
    return problem_from_error(
        api::make_error(ErrorCode::UnsupportedMediaType,
                        std::string("write the Content-Type as \"multipart/form-data\" in lower "
                                    "case; accepted: ") +
                            kAcceptedTypes));
  }
  if (type == "multipart/form-data") {
    auto boundary = multipart_boundary(req.get_header_value("Content-Type"));
    if (!boundary) return problem_from_error(boundary.error());
    MultipartCollector parts(limits);
    const bool ok = reader(
        [&](const httplib::MultipartFormData& part) {
          return parts.on_part(part.name, part.filename);
        },
        [&](const char* data, std::size_t size) { return parts.on_data(data, size); });
    if (!ok) return parts.error() ? problem_from_error(*parts.error()) : read_failure(res, limit);
    auto upload = parts.finish();
    if (!upload) return problem_from_error(upload.error());
    request.upload = std::move(upload->upload);
    request.environment_bytes = std::move(upload->environment_bytes);
    return std::nullopt;
  }
  return problem_from_error(api::make_error(
      ErrorCode::UnsupportedMediaType,
      std::string(type.empty() ? "the request has no Content-Type header; accepted: "
                               : "Content-Type is not accepted; accepted: ") +
          kAcceptedTypes));
}

void handle_swatches(const RouteContext& c, const Request& req, Response& res,
                     const httplib::ContentReader& reader) {
  auto read = read_swatch_request(c, req, res, reader);
  if (!read) return;
  const SwatchRequest& request = *read;
  const auto probe = c.results ? c.results->probe(request) : std::nullopt;
  if (probe && c.results->answer(*probe, req, res)) return;  // 304, or a hit
  auto response = c.runner.run(request);
  if (!response) {
    c.reply.error(res, response.error());
    return;
  }
  record_render(*response);
  res.status = 200;
  for (const auto& [name, value] : response->headers) res.set_header(name, value);
  res.set_header("Server-Timing", server_timing(response->timings));
  if (probe) {
    c.results->store(*probe, *response, res);
  } else {
    res.set_header("Cache-Control", "no-store");
  }
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_header("Content-Type", response->content_type);
  res.body = std::move(response->body);
}

}  // namespace

std::optional<SwatchRequest> read_swatch_request(const RouteContext& c, const Request& req,
                                                 Response& res,
                                                 const httplib::ContentReader& reader) {
  if (!c.ready.load()) {
    c.reply.error(res, api::make_error(ErrorCode::NotReady,
                                       "the service is stopping; retry on another instance"));
    return std::nullopt;
  }
  if (!c.runner.ready()) {
    auto e = api::make_error(ErrorCode::NotReady, "no render worker is ready yet; retry shortly");
    e.retry_after_s = c.runner.retry_after_s();
    c.reply.error(res, e);
    return std::nullopt;
  }
  auto params = parse_query(req.target);
  if (!params) {
    c.reply.error(res, params.error());
    return std::nullopt;
  }
  // format=auto becomes the format Accept asks for, before the cache key is taken; every answer
  // to it (200, 304, a problem) then depends on Accept.
  if (resolve_auto_format(*params, req.get_header_value("Accept")))
    res.set_header("Vary", "Accept");
  SwatchRequest request;
  request.params = std::move(*params);
  if (auto p = read_upload(req, reader, res, c.service.config().limits, request)) {
    c.reply.problem(res, *p);
    return std::nullopt;
  }
  return request;
}

bool path_matches(std::string_view pattern, std::string_view path) {
  for (;;) {
    const std::size_t p_end = std::min(pattern.find('/', 1), pattern.size());
    const std::size_t s_end = std::min(path.find('/', 1), path.size());
    const std::string_view p = pattern.substr(0, p_end), s = path.substr(0, s_end);
    if (p == kIdSegment ? s.size() < 2 : p != s) return false;  // "/" alone is no id
    pattern.remove_prefix(p_end);
    path.remove_prefix(s_end);
    if (pattern.empty() || path.empty()) return pattern.empty() && path.empty();
  }
}

const Route* find_route(std::string_view path) {
  for (const Route& r : kRoutes) {
    if (path_matches(r.path, path)) return &r;
  }
  static constexpr Route kStaticFile{"", "GET, HEAD"};
  return find_static_file(path) != nullptr ? &kStaticFile : nullptr;
}

bool route_allows(const Route& route, std::string_view method) {
  bool found = false;
  for_each_method(route, [&](std::string_view m) { found = found || m == method; });
  return found;
}

std::string route_regex(const Route& route) {
  std::string out = route.path;
  for (std::size_t at = out.find(kIdSegment); at != std::string::npos; at = out.find(kIdSegment))
    out.replace(at, kIdSegment.size(), "/([^/]+)");
  return out;
}

std::string route_list() {
  std::vector<std::string> entries;
  for (const Route& r : kRoutes) {
    for_each_method(r, [&](std::string_view m) {
      if (m == "HEAD") return;
      std::string e = std::string(m) + " " + r.path;
      if (r.note != nullptr) e += std::string(" (") + r.note + ")";
      entries.push_back(std::move(e));
    });
  }
  std::string out;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    if (i > 0) out += i + 1 == entries.size() ? " and " : ", ";
    out += entries[i];
  }
  return out;
}

void install_routes(httplib::Server& svr, const RouteContext& context) {
  const RouteContext c = context;
  svr.Post("/v1/swatches",
           [c](const Request& req, Response& res, const httplib::ContentReader& reader) {
             handle_swatches(c, req, res, reader);
           });
  svr.Get("/healthz", [c](const Request&, Response& res) {
    c.reply.json(res, 200, {{"status", "ok"}});
  });
  svr.Get("/readyz", [c](const Request&, Response& res) {
    if (!c.ready.load()) {
      c.reply.error(res, api::make_error(ErrorCode::NotReady, "the service is stopping"));
    } else if (!c.runner.ready()) {
      c.reply.error(res, api::make_error(ErrorCode::NotReady, "no render worker is ready yet"));
    } else {
      c.reply.json(res, 200, {{"status", "ready"}});
    }
  });
  svr.Get("/v1/info",
          [c](const Request&, Response& res) { c.reply.json(res, 200, c.service.info()); });
  svr.Get("/metrics", [c](const Request&, Response& res) {
    const RenderLoad load = c.runner.load();
    res.status = 200;
    res.set_content(c.metrics.scrape({load.active, load.waiting, load.worker_resident_bytes}),
                    kMetricsContentType);
    res.set_header("Cache-Control", "no-store");
  });
  install_job_routes(svr, c);  // /v1/jobs, /v1/jobs/{id}, /v1/jobs/{id}/result
  add_static_routes(svr);      // GET / and the files of the upload page
}

}  // namespace swatchd::server
