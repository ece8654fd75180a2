// Writing answers into an httplib::Response: problem+json for every error (with Retry-After on a
// 503: the error's own retry_after_s when it has one, else the server's default) and JSON for the
// small GET routes. Nothing from the request is copied into a header.
#pragma once

#include <httplib.h>

#include <nlohmann/json.hpp>

#include "api/error.hpp"
#include "server/problem.hpp"

namespace swatchd::server {

class Reply {
 public:
  explicit Reply(int retry_after_seconds) : retry_after_seconds_(retry_after_seconds) {}

  void problem(httplib::Response& res, const Problem& p) const;
  void error(httplib::Response& res, const api::ApiError& e) const;
  void json(httplib::Response& res, int status, const nlohmann::json& j) const;

 private:
  int retry_after_seconds_;
};

}  // namespace swatchd::server
