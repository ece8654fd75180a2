#include "server/access_log.hpp"

#include <cmath>
#include <cstdio>
#include <ctime>
#include <utility>

#include <nlohmann/json.hpp>

namespace swatchd::server {
namespace {

// RFC 3339 in UTC with milliseconds: 2026-12-16T19:38:24.123Z.
std::string utc_time(std::chrono::system_clock::time_point t) {
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(t.time_since_epoch());
  const std::time_t s = static_cast<std::time_t>(ms.count() / 1000);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char buf[64];  // room for any int the fields hold (-Wformat-truncation)
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec,
                static_cast<int>(ms.count() % 1000));
  return buf;
}

double round_ms(double ms) {
  return std::round(ms * 100.0) / 100.0;
}

}  // namespace

std::string access_log_line(const RequestRecord& r) {
  nlohmann::json j = {{"time", utc_time(r.time)}, {"id", r.id},
                      {"method", r.method},       {"route", r.route},
                      {"status", r.status},       {"bytes_in", r.bytes_in},
                      {"bytes_out", r.bytes_out}, {"ms", {{"total", round_ms(r.total_ms)}}}};
  if (r.rendered) {
    const Timings& t = r.timings;
    j["ms"]["queue"] = round_ms(t.queue_ms);
    j["ms"]["parse"] = round_ms(t.parse_ms);
    j["ms"]["render"] = round_ms(t.render_ms);
    j["ms"]["tonemap"] = round_ms(t.tonemap_ms);
    j["ms"]["encode"] = round_ms(t.encode_ms);
    j["swatches"] = r.stats.swatches;
    j["preset"] = r.stats.preset;
    j["warnings"] = r.warnings;
  }
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

AccessLog::AccessLog(Sink sink) : sink_(std::move(sink)) {}

void AccessLog::write(const RequestRecord& record) {
  std::string line = access_log_line(record) + "\n";
  std::lock_guard lock(mutex_);
  if (sink_) {
    sink_(line);
    return;
  }
  std::fwrite(line.data(), 1, line.size(), stderr);
  std::fflush(stderr);
}

}  // namespace swatchd::server
