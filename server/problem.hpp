// RFC 9457 problem details (application/problem+json) for every non-2xx answer of the HTTP
// server. The body is built from api::ApiError; the status comes from api::http_status, never
// from here.
//
// Members:
//   type    "https://swatchd.dev/problems/<code>" for an api::ErrorCode (one URI per stable code,
//           so clients may switch on either `type` or `code`); "about:blank" for the few
//           protocol-level answers that have no api::ErrorCode (405, 414, 431, a bad request
//           line): RFC 9457 section 4.2.1, the problem means no more than its HTTP status.
//   title   a short, fixed summary of the type (never request text)
//   status  the HTTP status code, equal to the response's status
//   code    api::code_name(code), or a protocol code ("method_not_allowed", "bad_request", ...)
//   detail  what went wrong for this request: names the field, the value and the rule
//   field   the query parameter or multipart part concerned, when there is one
//   pointer RFC 6901 pointer into the uploaded glTF, when there is one
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "api/error.hpp"

namespace swatchd::server {

inline constexpr const char* kProblemContentType = "application/problem+json";
inline constexpr const char* kProblemTypeBase = "https://swatchd.dev/problems/";

struct Problem {
  int status = 500;
  std::string type = "about:blank";
  std::string title;
  std::string code;
  std::string detail;
  std::string field;    // omitted from the JSON when empty
  std::string pointer;  // omitted from the JSON when empty
};

// The problem for an ApiError: status = api::http_status(code), type = kProblemTypeBase + code.
Problem problem_from_error(const api::ApiError& error);

// A protocol-level problem without an api::ErrorCode (type "about:blank", title = the HTTP reason
// phrase). `code` must be a fixed snake_case string, never request text.
Problem protocol_problem(int status, std::string code, std::string detail);

// The fixed title of an error code ("Invalid option", "Service busy", ...).
const char* problem_title(api::ErrorCode code);

// The HTTP reason phrase for a status ("Method Not Allowed"), "Error" for an unknown one.
const char* reason_phrase(int status);

nlohmann::json to_json(const Problem& problem);

// Serialised problem+json. Never throws on bad UTF-8 in detail (invalid sequences are replaced
// with U+FFFD), so it is safe inside httplib's error and exception handlers.
std::string problem_body(const Problem& problem);
std::string problem_body(const api::ApiError& error);

}  // namespace swatchd::server
