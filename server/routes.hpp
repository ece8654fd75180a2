// The routes of the HTTP API, and their handlers:
//   POST /v1/swatches   body: model/gltf-binary (GLB), model/gltf+json (.gltf) or
//                       multipart/form-data (server/multipart.hpp); query -> api::Params
//   GET  /healthz       200 {"status":"ok"} while the process serves requests
//   GET  /readyz        200 {"status":"ready"}, or 503 not_ready while the server is stopping
//                       or no renderer is ready (RenderRunner::ready: no worker up yet)
//   GET  /v1/info       SwatchService::info()
//   GET  /metrics       Prometheus text format (server/metrics.hpp)
//   GET  /              the upload page, and its files (server/static_page.hpp)
// find_route is the one lookup: the guards answer 404 and 405 (+ Allow) from it.
#pragma once

#include <httplib.h>

#include <atomic>
#include <string>
#include <string_view>

#include "server/metrics.hpp"
#include "server/render_runner.hpp"
#include "server/reply.hpp"
#include "server/result_cache_http.hpp"
#include "server/swatch_service.hpp"

namespace swatchd::server {

struct Route {
  const char* path;
  const char* allow;           // the Allow header of a 405
  bool post;                   // POST with a body; otherwise GET and HEAD
  const char* note = nullptr;  // said after the route in the 404's list
};
inline constexpr Route kRoutes[] = {
    {"/v1/swatches", "POST", true},
    {"/healthz", "GET, HEAD", false},
    {"/readyz", "GET, HEAD", false},
    {"/v1/info", "GET, HEAD", false},
    {"/metrics", "GET, HEAD", false},  // Prometheus text format
    {"/", "GET, HEAD", false, "the upload page"},
};

// The route of `path`: a row of kRoutes, or a file of the upload page; nullptr when none.
const Route* find_route(std::string_view path);
// "POST /v1/swatches, GET /healthz, ... and GET / (the upload page)": kRoutes, for the 404.
std::string route_list();

// What the handlers need; every member outlives the server.
struct RouteContext {
  SwatchService& service;
  RenderRunner& runner;
  const std::atomic<bool>& ready;  // false: /readyz and new renders answer 503 not_ready
  const Reply& reply;
  Metrics& metrics;
  CachedSwatches* results = nullptr;  // the result cache and ETags; nullptr: none
};

void install_routes(httplib::Server& svr, const RouteContext& context);

}  // namespace swatchd::server
