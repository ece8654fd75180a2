// The result cache at the edge of POST /v1/swatches. Before the render: the request's content key
// (server/result_cache_key.hpp), its strong ETag, 304 when If-None-Match names it (nothing is
// rendered or looked up), the stored answer on a hit. After a render: the answer stored, with its
// ETag and Cache-Control. Hits and misses are ResultCache::stats() (for /metrics).
#pragma once

#include <httplib.h>

#include <optional>
#include <string>
#include <string_view>

#include "server/etag.hpp"
#include "server/result_cache.hpp"
#include "server/swatch_service.hpp"

namespace swatchd::server {

// An answer is named by its inputs, so the ETag holds across restarts and replicas of one build;
// clients revalidate (If-None-Match) rather than reuse it unasked.
inline constexpr const char* kResultCacheControl = "private, no-cache";

struct ResultProbe {
  std::string key;   // 64 hex digits
  std::string etag;  // "\"<key>\""
};

class CachedSwatches {
 public:
  CachedSwatches(ResultCache& cache, std::string renderer_version, ServiceConfig service);

  // nullopt when the options do not parse: the render then answers with the problem.
  std::optional<ResultProbe> probe(const SwatchRequest& request) const;
  // True when `res` is answered: 304 Not Modified, or 200 from the cache.
  bool answer(const ResultProbe& probe, const httplib::Request& req, httplib::Response& res);
  // Stores a rendered answer and sets ETag, Cache-Control and Swatch-Cache: miss on `res`.
  void store(const ResultProbe& probe, const SwatchResponse& response, httplib::Response& res);

  ResultCache& cache() { return cache_; }
  const std::string& renderer_version() const { return renderer_version_; }

 private:
  ResultCache& cache_;
  std::string renderer_version_;
  ServiceConfig service_;
};

}  // namespace swatchd::server
