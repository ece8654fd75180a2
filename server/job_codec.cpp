#include "server/job_codec.hpp"

#include "server/wire_codec.hpp"

namespace swatchd::server {
namespace {

using wire::Reader;
using wire::Writer;

constexpr std::uint32_t kRequestTag = 0x4a524551;  // "JREQ"
constexpr std::uint32_t kOutputTag = 0x4a4f5554;   // "JOUT"
constexpr std::uint32_t kProblemTag = 0x4a505242;  // "JPRB"

void put_pairs(Writer& w, const std::vector<std::pair<std::string, std::string>>& pairs) {
  w.u64(pairs.size());
  for (const auto& [k, v] : pairs) {
    w.str(k);
    w.str(v);
  }
}
void get_pairs(Reader& r, std::vector<std::pair<std::string, std::string>>& pairs) {
  const std::size_t n = r.count(16);
  for (std::size_t i = 0; i < n && !r.failed(); ++i) {
    std::string k, v;
    r.str(k);
    r.str(v);
    pairs.emplace_back(std::move(k), std::move(v));
  }
}

template <class T>
api::Expected<T> finish(Reader& r, T value, const char* what) {
  if (r.failed() || !r.at_end())
    return api::make_error(api::ErrorCode::Internal,
                           std::string("a stored job ") + what + " does not decode: " +
                               (r.failed() ? r.failure() : "bytes after its end"));
  return value;
}

bool tag_ok(Reader& r, std::uint32_t tag) {
  std::uint32_t t = 0;
  r.u32(t);
  return t == tag;
}

api::ApiError bad_tag(const char* what) {
  return api::make_error(api::ErrorCode::Internal,
                         std::string("a stored job ") + what + " has the wrong tag");
}

}  // namespace

std::string encode_job_request(const SwatchRequest& request) {
  Writer w;
  w.u32(kRequestTag);
  w.u32(request.upload.kind == api::Upload::Kind::Glb ? 1 : 0);
  w.str(request.upload.document);
  w.u64(request.upload.resources.size());
  for (const auto& [name, bytes] : request.upload.resources) {
    w.str(name);
    w.str(bytes);
  }
  put_pairs(w, request.params);
  w.boolean(request.environment_bytes.has_value());
  w.str(request.environment_bytes.value_or(""));
  return w.take();
}

api::Expected<SwatchRequest> decode_job_request(std::string_view bytes) {
  Reader r(bytes);
  if (!tag_ok(r, kRequestTag)) return bad_tag("request");
  SwatchRequest q;
  std::uint32_t kind = 0;
  r.u32(kind);
  q.upload.kind = kind == 1 ? api::Upload::Kind::Glb : api::Upload::Kind::GltfJson;
  r.str(q.upload.document);
  const std::size_t n = r.count(16);
  for (std::size_t i = 0; i < n && !r.failed(); ++i) {
    std::string name, data;
    r.str(name);
    r.str(data);
    q.upload.resources.emplace(std::move(name), std::move(data));
  }
  get_pairs(r, q.params);
  bool has_env = false;
  r.boolean(has_env);
  std::string env;
  r.str(env);
  if (has_env) q.environment_bytes = std::move(env);
  return finish(r, std::move(q), "request");
}

std::string encode_job_output(const JobOutput& output) {
  Writer w;
  w.u32(kOutputTag);
  w.str(output.body);
  w.str(output.content_type);
  put_pairs(w, output.headers);
  return w.take();
}

api::Expected<JobOutput> decode_job_output(std::string_view bytes) {
  Reader r(bytes);
  if (!tag_ok(r, kOutputTag)) return bad_tag("result");
  JobOutput o;
  r.str(o.body);
  r.str(o.content_type);
  get_pairs(r, o.headers);
  return finish(r, std::move(o), "result");
}

std::string encode_job_problem(const api::ApiError& e) {
  Writer w;
  w.u32(kProblemTag);
  w.u32(static_cast<std::uint32_t>(e.code));
  w.str(e.detail);
  w.str(e.field);
  w.str(e.pointer);
  w.i32(e.retry_after_s);
  return w.take();
}

std::optional<api::ApiError> decode_job_problem(std::string_view bytes) {
  Reader r(bytes);
  if (!tag_ok(r, kProblemTag)) return std::nullopt;
  api::ApiError e;
  e.code = r.enumeration<api::ErrorCode>(std::uint32_t(api::ErrorCode::DeadlineExceeded));
  r.str(e.detail);
  r.str(e.field);
  r.str(e.pointer);
  r.i32(e.retry_after_s);
  if (r.failed() || !r.at_end()) return std::nullopt;
  return e;
}

}  // namespace swatchd::server
