// What is refused before a handler runs, i.e. before any body byte is read (threats T8-T12,
// docs/threats.md), checked in this order:
//   Transfer-Encoding (any)                  411 length_required
//   Content-Encoding other than identity     415 unsupported_media_type
//   Range (any)                              416 range_not_satisfiable
//   a path no route has                      404 not_found
//   a method the route does not take         405 method_not_allowed (+ Allow)
//   POST without Content-Length              411 length_required
//   repeated / non-numeric Content-Length    400 malformed_upload
//   Content-Length > limits.max_body_bytes   413 payload_too_large (limit named in detail)
//   no or a wrong bearer token (server/auth)  401 unauthorized (+ WWW-Authenticate)
// install_guards also turns httplib's own error statuses and handler exceptions into
// problem+json: no exception text in headers, and no Range applied to any answer.
#pragma once

#include <httplib.h>

#include <cstddef>
#include <optional>

#include "server/auth.hpp"
#include "server/problem.hpp"
#include "server/reply.hpp"

namespace swatchd::server {

// nullopt: let the request through.
std::optional<Problem> guard(const httplib::Request& req, std::size_t body_limit);

// The problem for one of httplib's own error statuses (bad request line, 414, a broken Range...).
Problem problem_for_status(int status, std::size_t body_limit);

// The pre-routing and Expect: 100-continue checks, the error handler and the exception handler.
// `auth` (may be nullptr: none) answers 401 after the checks above (server/auth.hpp).
void install_guards(httplib::Server& svr, const Reply& reply, std::size_t body_limit,
                    const Auth* auth = nullptr);

}  // namespace swatchd::server
