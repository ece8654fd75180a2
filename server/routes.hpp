// The routes of the HTTP API, and their handlers:
//   POST /v1/swatches   body: model/gltf-binary (GLB), model/gltf+json (.gltf) or
//                       multipart/form-data (server/multipart.hpp); query -> api::Params
//   /v1/jobs...         the same request, rendered in the background (server/job_routes.hpp)
//   GET  /healthz       200 {"status":"ok"} while the process serves requests
//   GET  /readyz        200 {"status":"ready"}, or 503 not_ready while the server is stopping
//                       or no renderer is ready (RenderRunner::ready: no worker up yet)
//   GET  /v1/info       SwatchService::info()
//   GET  /metrics       Prometheus text format (server/metrics.hpp)
//   GET  /              the upload page, and its files (server/static_page.hpp)
// find_route is the one lookup: the guards answer 404 and 405 (+ Allow) from it, the metrics take
// its pattern as the route label (never the id in the path), install_routes registers the same
// pattern with httplib (route_regex).
#pragma once

#include <httplib.h>

#include <atomic>
#include <optional>
#include <string>
#include <string_view>

#include "server/job_store.hpp"
#include "server/metrics.hpp"
#include "server/render_runner.hpp"
#include "server/reply.hpp"
#include "server/result_cache_http.hpp"
#include "server/swatch_service.hpp"

namespace swatchd::server {

struct Route {
  // The path, segment by segment; a segment "{id}" matches any one non-empty segment.
  const char* path;
  const char* allow;           // the methods it takes (HEAD with GET): the Allow header of a 405
  const char* note = nullptr;  // said after the route in the 404's list
};
inline constexpr Route kRoutes[] = {
    {"/v1/swatches", "POST"},
    {"/v1/jobs", "POST"},
    {"/v1/jobs/{id}", "GET, HEAD, DELETE"},
    {"/v1/jobs/{id}/result", "GET, HEAD"},
    {"/healthz", "GET, HEAD"},
    {"/readyz", "GET, HEAD"},
    {"/v1/info", "GET, HEAD"},
    {"/metrics", "GET, HEAD"},  // Prometheus text format
    {"/", "GET, HEAD", "the upload page"},
};

// True when `path` matches the pattern (exact segments, "{id}" for any one of them).
bool path_matches(std::string_view pattern, std::string_view path);
// The route of `path`: a row of kRoutes, or a file of the upload page; nullptr when none.
const Route* find_route(std::string_view path);
// True when the route takes `method` (one of the words of its allow list).
bool route_allows(const Route& route, std::string_view method);
// The route's pattern as httplib's regex: "{id}" becomes a group, "([^/]+)".
std::string route_regex(const Route& route);
// "POST /v1/swatches, ..., GET /v1/jobs/{id}, DELETE /v1/jobs/{id}, ... and GET / (the upload
// page)": kRoutes, one entry per method but HEAD, for the 404.
std::string route_list();

// What the handlers need; every member outlives the server.
struct RouteContext {
  SwatchService& service;
  RenderRunner& runner;
  const std::atomic<bool>& ready;  // false: /readyz and new renders answer 503 not_ready
  const Reply& reply;
  Metrics& metrics;
  CachedSwatches* results = nullptr;  // the result cache and ETags; nullptr: none
  JobStore* jobs = nullptr;           // /v1/jobs; nullptr: those routes answer 503
};

void install_routes(httplib::Server& svr, const RouteContext& context);

// The request of POST /v1/swatches and POST /v1/jobs: the readiness checks, the query, format=auto
// (Vary: Accept on `res`), the body. nullopt when `res` holds the problem already.
std::optional<SwatchRequest> read_swatch_request(const RouteContext& c, const httplib::Request& req,
                                                 httplib::Response& res,
                                                 const httplib::ContentReader& reader);

}  // namespace swatchd::server
