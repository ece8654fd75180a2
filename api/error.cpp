#include "api/error.hpp"

namespace swatchd::api {

const char* code_name(ErrorCode code) {
  switch (code) {
    case ErrorCode::MalformedOption:
      return "malformed_option";
    case ErrorCode::MalformedUpload:
      return "malformed_upload";
    case ErrorCode::LengthRequired:
      return "length_required";
    case ErrorCode::PayloadTooLarge:
      return "payload_too_large";
    case ErrorCode::RangeNotSatisfiable:
      return "range_not_satisfiable";
    case ErrorCode::UnsupportedMediaType:
      return "unsupported_media_type";
    case ErrorCode::InvalidOption:
      return "invalid_option";
    case ErrorCode::InvalidGltf:
      return "invalid_gltf";
    case ErrorCode::UnsafeUri:
      return "unsafe_uri";
    case ErrorCode::MissingResource:
      return "missing_resource";
    case ErrorCode::UnsupportedExtension:
      return "unsupported_extension";
    case ErrorCode::LimitExceeded:
      return "limit_exceeded";
    case ErrorCode::StrictWarning:
      return "strict_warning";
    case ErrorCode::Unauthorized:
      return "unauthorized";
    case ErrorCode::NotFound:
      return "not_found";
    case ErrorCode::Busy:
      return "busy";
    case ErrorCode::NotReady:
      return "not_ready";
    case ErrorCode::RenderFailed:
      return "render_failed";
    case ErrorCode::Internal:
      return "internal";
    case ErrorCode::WorkerCrashed:
      return "worker_crashed";
    case ErrorCode::WorkerMemoryLimit:
      return "worker_memory_limit";
    case ErrorCode::DeadlineExceeded:
      return "deadline_exceeded";
  }
  return "internal";
}

int http_status(ErrorCode code) {
  switch (code) {
    case ErrorCode::MalformedOption:
    case ErrorCode::MalformedUpload:
      return 400;
    case ErrorCode::Unauthorized:
      return 401;
    case ErrorCode::NotFound:
      return 404;
    case ErrorCode::LengthRequired:
      return 411;
    case ErrorCode::PayloadTooLarge:
      return 413;
    case ErrorCode::UnsupportedMediaType:
      return 415;
    case ErrorCode::RangeNotSatisfiable:
      return 416;
    case ErrorCode::InvalidOption:
    case ErrorCode::InvalidGltf:
    case ErrorCode::UnsafeUri:
    case ErrorCode::MissingResource:
    case ErrorCode::UnsupportedExtension:
    case ErrorCode::LimitExceeded:
    case ErrorCode::StrictWarning:
      return 422;
    case ErrorCode::Busy:
    case ErrorCode::NotReady:
    case ErrorCode::DeadlineExceeded:
      return 503;
    case ErrorCode::RenderFailed:
    case ErrorCode::Internal:
    case ErrorCode::WorkerCrashed:
    case ErrorCode::WorkerMemoryLimit:
      return 500;
  }
  return 500;
}

}  // namespace swatchd::api
