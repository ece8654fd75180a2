// What the HTTP server records of each request, around httplib and on the connection's thread:
//   - the request id (server/request_id) on every answer and as "request_id" in every
//     problem+json, set just before the answer is written (httplib's post-routing handler);
//   - the access-log line (server/access_log) and the request metrics (server/metrics), once
//     the answer has been written, with the bytes read and written on the connection.
// The /v1/swatches handler adds what its render counted through record_render(), which counts
// the render's own metrics at once, before the answer goes out: a scrape that follows a render's
// answer sees that render.
#pragma once

#include <httplib.h>

#include <optional>

#include "server/access_log.hpp"
#include "server/connection.hpp"
#include "server/metrics.hpp"
#include "server/swatch_service.hpp"

namespace swatchd::server {

class RequestObserver final : public ConnectionObserver {
 public:
  // `log` empty: no access log. Both outlive the observer.
  RequestObserver(Metrics& metrics, AccessLog* log) : metrics_(metrics), log_(log) {}

  void install(httplib::Server& svr);  // the post-routing handler and the logger

  void begin() override;
  void end(std::size_t bytes_in, std::size_t bytes_out) override;
  void abandon() override;  // forgets the request: no metrics, no log line

 private:
  Metrics& metrics_;
  AccessLog* log_;
};

// The response of this thread's request: its render metrics now, its log line later; a no-op
// outside a request the observer watches.
void record_render(const SwatchResponse& response);
// A render no request's thread watches (an async job's, server/job_routes): its render metrics,
// counted as record_render counts a request's.
void count_job_render(Metrics& metrics, const SwatchResponse& response);

// The label of a path: its kRoutes pattern, "static" for a file of the upload page, "none".
const char* route_label(std::string_view path);

}  // namespace swatchd::server
