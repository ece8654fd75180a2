// Request ids (X-Request-Id). A client's id is kept when it is sane: 1..64 characters of
// [A-Za-z0-9._:+=/@-] (so never CR, LF, quotes, spaces or other bytes that could split a header or
// a log line) and the header appears once; otherwise the server makes one. The id is echoed on
// every response, in every problem+json ("request_id") and in the access log (server/observer).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include <httplib.h>

namespace swatchd::server {

inline constexpr const char* kRequestIdHeader = "X-Request-Id";
inline constexpr std::size_t kMaxRequestIdLength = 64;

bool is_sane_request_id(std::string_view id);

// 32 lower-case hex digits (128 random bits).
std::string new_request_id();

// The request's own id when it is sane, else a new one.
std::string request_id_for(const httplib::Request& req);

}  // namespace swatchd::server
