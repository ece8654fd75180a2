#include "server/multipart.hpp"

#include <cctype>
#include <utility>

namespace swatchd::server {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// RFC 2046 bchars: DIGIT / ALPHA / "'" / "(" / ")" / "+" / "_" / "," / "-" / "." / "/" / ":" /
// "=" / "?" / " " (space not last).
bool is_bchar(char c) {
  if (std::isalnum(static_cast<unsigned char>(c))) return true;
  switch (c) {
    case '\'':
    case '(':
    case ')':
    case '+':
    case '_':
    case ',':
    case '-':
    case '.':
    case '/':
    case ':':
    case '=':
    case '?':
    case ' ':
      return true;
    default:
      return false;
  }
}

}  // namespace

std::string media_type(std::string_view content_type) {
  auto semi = content_type.find(';');
  return lower(trim(content_type.substr(0, semi)));
}

api::Expected<std::string> multipart_boundary(std::string_view content_type) {
  using api::ErrorCode;
  auto bad = [](std::string detail) {
    return api::make_error(ErrorCode::MalformedUpload, std::move(detail));
  };
  std::string_view rest = content_type;
  auto semi = rest.find(';');
  while (semi != std::string_view::npos) {
    rest.remove_prefix(semi + 1);
    semi = rest.find(';');
    std::string_view param = trim(rest.substr(0, semi));
    auto eq = param.find('=');
    if (eq == std::string_view::npos || lower(trim(param.substr(0, eq))) != "boundary") continue;
    std::string_view value = trim(param.substr(eq + 1));
    if (value.size() >= 2 && value.front() == '"' && value.back() == '"') {
      value = value.substr(1, value.size() - 2);
    }
    if (value.empty()) return bad("multipart/form-data Content-Type has an empty boundary");
    if (value.size() > 70) {
      return bad("multipart/form-data boundary is " + std::to_string(value.size()) +
                 " characters long; RFC 2046 allows at most 70");
    }
    for (char c : value) {
      if (!is_bchar(c)) {
        return bad("multipart/form-data boundary holds a character RFC 2046 does not allow");
      }
    }
    if (value.back() == ' ') return bad("multipart/form-data boundary must not end in a space");
    return std::string(value);
  }
  return bad("multipart/form-data Content-Type has no boundary parameter");
}

bool MultipartCollector::fail(api::ApiError error) {
  if (!error_) error_ = std::move(error);
  sink_ = nullptr;
  return false;
}

bool MultipartCollector::on_part(const std::string& name, const std::string& filename) {
  using api::ErrorCode;
  if (error_) return false;
  ++parts_;
  if (parts_ > limits_.max_multipart_parts) {
    return fail(api::make_error(ErrorCode::LimitExceeded,
                                "the multipart body has more than " +
                                    std::to_string(limits_.max_multipart_parts) +
                                    " parts (SWATCHD_MAX_PARTS)",
                                name));
  }
  if (name == kGltfPart) {
    if (have_gltf_) {
      return fail(api::make_error(ErrorCode::MalformedUpload,
                                  "the multipart body has more than one \"gltf\" part", name));
    }
    have_gltf_ = true;
    target_ = Target::Gltf;
    sink_ = &out_.upload.document;
    return true;
  }
  if (name == kEnvironmentPart) {
    if (out_.environment_bytes) {
      return fail(api::make_error(ErrorCode::MalformedUpload,
                                  "the multipart body has more than one \"environment\" part",
                                  name));
    }
    target_ = Target::Environment;
    out_.environment_bytes.emplace();
    sink_ = &*out_.environment_bytes;
    return true;
  }
  if (filename.empty()) {
    return fail(api::make_error(
        ErrorCode::MalformedUpload,
        "multipart part \"" + name +
            "\" has no filename; a resource part needs filename= equal to its relative uri",
        name));
  }
  auto [it, inserted] = out_.upload.resources.try_emplace(filename);
  if (!inserted) {
    return fail(api::make_error(ErrorCode::MalformedUpload,
                                "two multipart parts have the filename \"" + filename + "\"",
                                name));
  }
  target_ = Target::Resource;
  sink_ = &it->second;
  return true;
}

bool MultipartCollector::on_data(const char* data, std::size_t size) {
  if (error_) return false;
  if (sink_ == nullptr) return true;  // preamble bytes, if the parser ever hands us any
  if (target_ == Target::Environment && sink_->size() + size > limits_.max_environment_bytes) {
    return fail(api::make_error(api::ErrorCode::LimitExceeded,
                                "the environment part is over " +
                                    std::to_string(limits_.max_environment_bytes) +
                                    " bytes (SWATCHD_MAX_ENVIRONMENT_BYTES)",
                                kEnvironmentPart));
  }
  sink_->append(data, size);
  return true;
}

api::Expected<MultipartUpload> MultipartCollector::finish() {
  if (error_) return *error_;
  if (!have_gltf_) {
    return api::make_error(api::ErrorCode::MalformedUpload,
                           "the multipart body has no \"gltf\" part (the .gltf or .glb file)",
                           kGltfPart);
  }
  out_.upload.kind = api::sniff_upload_kind(out_.upload.document);
  sink_ = nullptr;
  return std::move(out_);
}

}  // namespace swatchd::server
