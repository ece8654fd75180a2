// The access log: one JSON object per answered request, one line each, written whole to stderr
// (or a test's sink). Its members are listed in docs/observability.md; every string is escaped by
// nlohmann::json, so no request byte can start a line of its own.
#pragma once

#include <chrono>
#include <cstddef>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "server/swatch_service.hpp"

namespace swatchd::server {

// What one request leaves behind, filled in as it goes (server/observer).
struct RequestRecord {
  std::chrono::system_clock::time_point time;  // when its first byte was awaited
  std::string id;                              // X-Request-Id as answered
  std::string method;
  std::string route;  // a kRoutes pattern, "static" or "none" (server/metrics.hpp)
  int status = 0;     // 0: nothing was answered (the client sent no request)
  std::size_t bytes_in = 0, bytes_out = 0;  // on the wire: request and answer, headers included
  double total_ms = 0;
  bool rendered = false;  // the fields below are set
  Timings timings;
  RenderStats stats;
  std::vector<std::string> warnings;  // stable warning codes
};

// The JSON line of a record, without the newline.
std::string access_log_line(const RequestRecord& record);

class AccessLog {
 public:
  using Sink = std::function<void(const std::string& line)>;  // gets the line with its newline
  explicit AccessLog(Sink sink = {});                         // empty: stderr
  void write(const RequestRecord& record);

 private:
  Sink sink_;
  std::mutex mutex_;  // one line at a time
};

}  // namespace swatchd::server
