#include "server/result_cache_http.hpp"

#include <chrono>
#include <cstdio>
#include <utility>

#include "server/environment_files.hpp"
#include "server/result_cache_key.hpp"

namespace swatchd::server {
namespace {

void set_common(httplib::Response& res, const ResultProbe& probe, const char* cache_state) {
  res.set_header("ETag", probe.etag);
  res.set_header("Cache-Control", kResultCacheControl);
  res.set_header("Swatch-Cache", cache_state);
}

}  // namespace

CachedSwatches::CachedSwatches(ResultCache& cache, std::string renderer_version,
                               ServiceConfig service)
    : cache_(cache), renderer_version_(std::move(renderer_version)), service_(std::move(service)) {}

std::optional<ResultProbe> CachedSwatches::probe(const SwatchRequest& request) const {
  auto options = api::parse_options(request.params, service_.limits);
  if (!options) return std::nullopt;
  std::string env_identity;
  if (!request.environment_bytes)
    if (auto file =
            find_environment_file(service_.environment_dir, options->environment, service_.limits))
      env_identity = file->key;
  ResultProbe p;
  p.key = result_key(request, *options, renderer_version_, env_identity);
  p.etag = "\"" + p.key + "\"";
  return p;
}

bool CachedSwatches::answer(const ResultProbe& probe, const httplib::Request& req,
                            httplib::Response& res) {
  if (req.has_header("If-None-Match") &&
      if_none_match_matches(req.get_header_value("If-None-Match"), probe.etag)) {
    res.status = 304;
    set_common(res, probe, "revalidated");
    return true;
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto hit = cache_.get(probe.key);
  if (!hit) return false;
  res.status = 200;
  for (const auto& [name, value] : hit->headers) res.set_header(name, value);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  char cache_timing[48];
  std::snprintf(cache_timing, sizeof cache_timing, ", cache;desc=hit;dur=%.2f", ms);
  res.set_header("Server-Timing", server_timing(Timings{}) + cache_timing);
  set_common(res, probe, "hit");
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_header("Content-Type", hit->content_type);
  res.body = std::move(hit->body);
  return true;
}

void CachedSwatches::store(const ResultProbe& probe, const SwatchResponse& response,
                           httplib::Response& res) {
  cache_.put(probe.key, CachedResult{response.body, response.content_type, response.headers});
  set_common(res, probe, "miss");
}

}  // namespace swatchd::server
