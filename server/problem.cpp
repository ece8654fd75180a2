#include "server/problem.hpp"

#include <utility>

namespace swatchd::server {

const char* problem_title(api::ErrorCode code) {
  using api::ErrorCode;
  switch (code) {
    case ErrorCode::MalformedOption:
      return "Malformed option";
    case ErrorCode::MalformedUpload:
      return "Malformed upload";
    case ErrorCode::LengthRequired:
      return "Content-Length required";
    case ErrorCode::PayloadTooLarge:
      return "Payload too large";
    case ErrorCode::RangeNotSatisfiable:
      return "Range requests are not served";
    case ErrorCode::UnsupportedMediaType:
      return "Unsupported media type";
    case ErrorCode::InvalidOption:
      return "Invalid option";
    case ErrorCode::InvalidGltf:
      return "Invalid glTF";
    case ErrorCode::UnsafeUri:
      return "Unsafe uri";
    case ErrorCode::MissingResource:
      return "Missing resource";
    case ErrorCode::UnsupportedExtension:
      return "Unsupported extension";
    case ErrorCode::LimitExceeded:
      return "Limit exceeded";
    case ErrorCode::StrictWarning:
      return "Warning in strict mode";
    case ErrorCode::Unauthorized:
      return "Unauthorized";
    case ErrorCode::NotFound:
      return "Not found";
    case ErrorCode::Busy:
      return "Service busy";
    case ErrorCode::NotReady:
      return "Service not ready";
    case ErrorCode::RenderFailed:
      return "Render failed";
    case ErrorCode::Internal:
      return "Internal error";
    case ErrorCode::WorkerCrashed:
      return "Render worker crashed";
    case ErrorCode::WorkerMemoryLimit:
      return "Render worker memory limit";
    case ErrorCode::DeadlineExceeded:
      return "Deadline exceeded";
  }
  return "Internal error";
}

const char* reason_phrase(int status) {
  switch (status) {
    case 400:
      return "Bad Request";
    case 401:
      return "Unauthorized";
    case 403:
      return "Forbidden";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    case 408:
      return "Request Timeout";
    case 411:
      return "Length Required";
    case 413:
      return "Payload Too Large";
    case 414:
      return "URI Too Long";
    case 415:
      return "Unsupported Media Type";
    case 416:
      return "Range Not Satisfiable";
    case 417:
      return "Expectation Failed";
    case 422:
      return "Unprocessable Content";
    case 429:
      return "Too Many Requests";
    case 431:
      return "Request Header Fields Too Large";
    case 500:
      return "Internal Server Error";
    case 501:
      return "Not Implemented";
    case 503:
      return "Service Unavailable";
    default:
      return "Error";
  }
}

Problem problem_from_error(const api::ApiError& error) {
  Problem p;
  p.status = api::http_status(error.code);
  p.code = api::code_name(error.code);
  p.type = std::string(kProblemTypeBase) + p.code;
  p.title = problem_title(error.code);
  p.detail = error.detail;
  p.field = error.field;
  p.pointer = error.pointer;
  return p;
}

Problem protocol_problem(int status, std::string code, std::string detail) {
  Problem p;
  p.status = status;
  p.type = "about:blank";
  p.title = reason_phrase(status);
  p.code = std::move(code);
  p.detail = std::move(detail);
  return p;
}

nlohmann::json to_json(const Problem& problem) {
  nlohmann::json j = {
      {"type", problem.type}, {"title", problem.title},   {"status", problem.status},
      {"code", problem.code}, {"detail", problem.detail},
  };
  if (!problem.field.empty()) j["field"] = problem.field;
  if (!problem.pointer.empty()) j["pointer"] = problem.pointer;
  return j;
}

std::string problem_body(const Problem& problem) {
  // detail/field/pointer can quote uploaded bytes: replace invalid UTF-8 instead of throwing.
  return to_json(problem).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string problem_body(const api::ApiError& error) {
  return problem_body(problem_from_error(error));
}

}  // namespace swatchd::server
