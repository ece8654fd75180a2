#include "server/guards.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <exception>
#include <string>
#include <string_view>

#include "server/routes.hpp"

namespace swatchd::server {
namespace {

using api::ErrorCode;
using httplib::Request;
using httplib::Response;
using HandlerResponse = httplib::Server::HandlerResponse;

// httplib parses Range before any handler runs and applies it to whatever body is written,
// error bodies included (threat T10: multi-range amplification). Every Range request is refused,
// and its parsed ranges are dropped so that the refusal itself is not sliced or multiplied.
// `req` is httplib's non-const local Request (process_request), handed to handlers as const&;
// modifying it through const_cast is well defined.
void drop_ranges(const Request& req) {
  const_cast<Request&>(req).ranges.clear();
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return std::string(s);
}

std::string over_limit(std::size_t body_limit) {
  return std::to_string(body_limit) + " bytes (SWATCHD_MAX_BODY_BYTES)";
}

std::optional<Problem> guard_encoding(const Request& req) {
  if (req.has_header("Transfer-Encoding")) {
    return problem_from_error(api::make_error(
        ErrorCode::LengthRequired,
        "Transfer-Encoding is not accepted (chunked bodies are refused): send the body with "
        "a Content-Length header"));
  }
  for (std::size_t i = 0, n = req.get_header_value_count("Content-Encoding"); i < n; ++i) {
    if (lower(trim(req.get_header_value("Content-Encoding", i))) != "identity") {
      return problem_from_error(api::make_error(
          ErrorCode::UnsupportedMediaType,
          "Content-Encoding is not accepted: send the body uncompressed (identity)"));
    }
  }
  if (req.has_header("Range")) {
    return problem_from_error(api::make_error(ErrorCode::RangeNotSatisfiable,
                                              "Range requests are not served: send the "
                                              "request without a Range header"));
  }
  return std::nullopt;
}

std::optional<Problem> guard_content_length(const Request& req, std::size_t body_limit) {
  const std::size_t count = req.get_header_value_count("Content-Length");
  if (count == 0) {
    return problem_from_error(api::make_error(
        ErrorCode::LengthRequired,
        "POST needs a Content-Length header (bodies without a length are refused)"));
  }
  if (count > 1) {
    return problem_from_error(api::make_error(
        ErrorCode::MalformedUpload, "the request has more than one Content-Length header"));
  }
  const std::string value = trim(req.get_header_value("Content-Length"));
  const bool digits =
      !value.empty() && value.size() <= 19 && std::all_of(value.begin(), value.end(), [](char c) {
        return std::isdigit(static_cast<unsigned char>(c)) != 0;
      });
  if (!digits) {
    return problem_from_error(api::make_error(ErrorCode::MalformedUpload,
                                              "Content-Length must be a decimal number of bytes"));
  }
  const unsigned long long length = std::stoull(value);
  if (length > body_limit) {
    return problem_from_error(api::make_error(
        ErrorCode::PayloadTooLarge, "the request body is " + std::to_string(length) +
                                        " bytes; the limit is " + over_limit(body_limit)));
  }
  return std::nullopt;
}

// Answers a refused request; a 405 names the methods the route takes.
void refuse(const Reply& reply, const Request& req, Response& res, const Problem& p) {
  drop_ranges(req);
  reply.problem(res, p);
  if (p.status == 405) {
    if (const Route* r = find_route(req.path)) res.set_header("Allow", r->allow);
  }
}

}  // namespace

std::optional<Problem> guard(const Request& req, std::size_t body_limit) {
  if (auto p = guard_encoding(req)) return p;
  const Route* route = find_route(req.path);
  if (route == nullptr) {
    return problem_from_error(
        api::make_error(ErrorCode::NotFound, "no such resource; the routes are " + route_list()));
  }
  if (!route_allows(*route, req.method)) {
    return protocol_problem(405, "method_not_allowed",
                            std::string("this resource only accepts ") + route->allow);
  }
  if (req.method == "POST") return guard_content_length(req, body_limit);
  return std::nullopt;
}

Problem problem_for_status(int status, std::size_t body_limit) {
  switch (status) {
    case 400:
      return protocol_problem(400, "bad_request",
                              "the request line, headers or body could not be parsed");
    case 404:
      return problem_from_error(api::make_error(ErrorCode::NotFound, "no such resource"));
    case 411:
      return problem_from_error(
          api::make_error(ErrorCode::LengthRequired, "a Content-Length header is required"));
    case 413:
      return problem_from_error(
          api::make_error(ErrorCode::PayloadTooLarge,
                          "the request body is over the limit of " + over_limit(body_limit)));
    case 414:
      return protocol_problem(
          414, "uri_too_long",
          "the request target is over 8192 bytes (the HTTP library's fixed limit); "
          "long ior or material lists are refused here before their own limits apply");
    case 415:
      return problem_from_error(
          api::make_error(ErrorCode::UnsupportedMediaType, "unsupported media type"));
    case 416:
      return problem_from_error(
          api::make_error(ErrorCode::RangeNotSatisfiable, "Range requests are not served"));
    case 417:
      return protocol_problem(417, "expectation_failed", "the Expect header is not supported");
    case 503:
      return problem_from_error(api::make_error(ErrorCode::NotReady, "the service is not ready"));
    default:
      if (status >= 500) {
        return problem_from_error(
            api::make_error(ErrorCode::Internal, "the request could not be handled"));
      }
      return protocol_problem(status, "http_" + std::to_string(status), "the request was refused");
  }
}

void install_guards(httplib::Server& svr, const Reply& reply, std::size_t body_limit,
                    const Auth* auth) {
  svr.set_pre_routing_handler([&reply, body_limit, auth](const Request& req, Response& res) {
    if (auto p = guard(req, body_limit)) {
      refuse(reply, req, res, *p);
      return HandlerResponse::Handled;
    }
    if (auto denied = auth ? auth->check(req) : std::nullopt) {
      refuse(reply, req, res, denied->problem);
      res.set_header("WWW-Authenticate", denied->challenge);
      return HandlerResponse::Handled;
    }
    return HandlerResponse::Unhandled;
  });

  // Expect: 100-continue must not invite a body the guards would refuse.
  svr.set_expect_100_continue_handler(
      [&reply, body_limit, auth](const Request& req, Response& res) {
        if (auto p = guard(req, body_limit)) {
          drop_ranges(req);
          reply.problem(res, *p);
          return p->status;
        }
        if (auto denied = auth ? auth->check(req) : std::nullopt) {
          reply.problem(res, denied->problem);
          res.set_header("WWW-Authenticate", denied->challenge);
          return 401;
        }
        return 100;
      });

  // Runs for every answer >= 400 (httplib's and ours) just before it is written.
  svr.set_error_handler(
      httplib::Server::HandlerWithResponse([&reply, body_limit](const Request& req, Response& res) {
        drop_ranges(req);
        if (res.get_header_value("Content-Type") == kProblemContentType) {
          return HandlerResponse::Handled;
        }
        try {
          const int status = res.status;
          res.headers.clear();
          reply.problem(res, problem_for_status(status, body_limit));
        } catch (...) {
          res.headers.clear();
          res.status = 500;
          res.body = R"({"type":"about:blank","title":"Internal Server Error","status":500,)"
                     R"("code":"internal","detail":"the request could not be handled"})";
          res.set_header("Content-Type", kProblemContentType);
        }
        return HandlerResponse::Handled;
      }));

  // Replaces httplib's default, which copies e.what() into an EXCEPTION_WHAT header.
  svr.set_exception_handler([&reply](const Request&, Response& res, std::exception_ptr ep) {
    std::string what = "unknown exception";
    try {
      if (ep) std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    for (char& ch : what) {
      if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) ch = ' ';
    }
    std::fprintf(stderr, "swatchd: unhandled exception in a request handler: %s\n", what.c_str());
    res.headers.clear();
    res.body.clear();
    reply.error(res, api::make_error(ErrorCode::Internal,
                                     "an unexpected error occurred while handling the request"));
  });
}

}  // namespace swatchd::server
