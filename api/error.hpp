// Errors and warnings as values: the one vocabulary api/, compute/ and server/ share.
// HTTP status codes are chosen here, in one place (http_status), and nowhere else.
#pragma once

#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace swatchd::api {

// Stable codes: clients may switch on code_name(); never renumber or rename one.
enum class ErrorCode {
  MalformedOption,      // 400: a query parameter / CLI flag that does not parse (not a number, ...)
  MalformedUpload,      // 400: bytes that are not a glTF/GLB/multipart body at all
  LengthRequired,       // 411: body without Content-Length (chunked is refused)
  PayloadTooLarge,      // 413: body over the configured limit
  RangeNotSatisfiable,  // 416: Range requests are not served
  UnsupportedMediaType,  // 415: Content-Type or Content-Encoding not accepted
  InvalidOption,         // 422: an option that parses but breaks a rule (ior 0.5, size 15)
  InvalidGltf,           // 422: a well-formed glTF that breaks a glTF rule (roughness 1.1)
  UnsafeUri,             // 422: a uri that could reach outside the upload
  MissingResource,       // 422: a resource the swatch needs is not in the upload
  UnsupportedExtension,  // 422: extensionsRequired names something that changes the look
  LimitExceeded,         // 422: a configured limit (JSON depth, pixels, swatch count)
  StrictWarning,         // 422: strict=true and the request produced a warning
  Unauthorized,          // 401 + WWW-Authenticate: no or a wrong bearer token (server/auth)
  NotFound,              // 404
  Busy,                  // 503 + Retry-After: the render queue is full
  NotReady,              // 503 + Retry-After: the server is stopping and takes no new work
  RenderFailed,          // 500: the device or a shader failed
  Internal,              // 500
  WorkerCrashed,         // 500: the worker process rendering the request died (it is respawned)
  WorkerMemoryLimit,     // 500: the worker passed its memory limit and was killed
  DeadlineExceeded,      // 503: the render did not finish before its deadline
};

const char* code_name(ErrorCode code);
int http_status(ErrorCode code);

struct ApiError {
  ErrorCode code = ErrorCode::Internal;
  std::string detail;     // names the field, the value and the rule
  std::string field;      // query parameter or multipart part, "" when it is not an option
  std::string pointer;    // RFC 6901 JSON pointer into the uploaded glTF, "" when none applies
  int retry_after_s = 0;  // 503: the Retry-After to send (0 = the server's default)
};

struct Warning {
  std::string code;  // stable, snake_case, e.g. "ior_with_unlit"
  std::string detail;
  std::string pointer;  // JSON pointer into the upload, "" when none applies
};
using Warnings = std::vector<Warning>;

// A value or an ApiError (std::expected is C++23).
template <class T>
class [[nodiscard]] Expected {
 public:
  Expected(T value) : v_(std::move(value)) {}
  Expected(ApiError error) : v_(std::move(error)) {}

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() & { return std::get<0>(v_); }
  const T& value() const& { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  const ApiError& error() const { return std::get<1>(v_); }

 private:
  std::variant<T, ApiError> v_;
};

struct Ok {};
using Status = Expected<Ok>;
inline Status ok_status() {
  return Ok{};
}

inline ApiError make_error(ErrorCode code, std::string detail, std::string field = {},
                           std::string pointer = {}) {
  return ApiError{code, std::move(detail), std::move(field), std::move(pointer)};
}

}  // namespace swatchd::api
