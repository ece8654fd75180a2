#include "server/reply.hpp"

#include <algorithm>
#include <string>

namespace swatchd::server {

void Reply::problem(httplib::Response& res, const Problem& p) const {
  res.status = p.status;
  res.body = problem_body(p);
  res.set_header("Content-Type", kProblemContentType);
  res.set_header("Cache-Control", "no-store");
  if (p.status == 503) {
    res.set_header("Retry-After", std::to_string(std::max(0, retry_after_seconds_)));
  }
}

void Reply::error(httplib::Response& res, const api::ApiError& e) const {
  problem(res, problem_from_error(e));
  if (res.status == 503 && e.retry_after_s > 0) {  // e.g. the scheduler's drain estimate
    res.headers.erase("Retry-After");              // a multimap: set_header adds
    res.set_header("Retry-After", std::to_string(e.retry_after_s));
  }
}

void Reply::json(httplib::Response& res, int status, const nlohmann::json& j) const {
  res.status = status;
  res.body = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  res.set_header("Content-Type", "application/json");
  res.set_header("Cache-Control", "no-store");
}

}  // namespace swatchd::server
