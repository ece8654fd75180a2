#include "server/worker_protocol.hpp"

#include <array>
#include <cstring>
#include <type_traits>
#include <vector>

#include "server/wire_codec.hpp"

namespace swatchd::server::wire {
namespace {

// Tripwires: a field added to one of these structs must be added to the codec below (and to the
// round-trip test), or it would silently not reach the worker. Update the size with the codec.
#define SWATCHD_SERIALISED(T, bytes)  \
  static_assert(sizeof(T) == (bytes), \
                #T " changed: serialise its new fields in server/worker_protocol.cpp")
SWATCHD_SERIALISED(api::TextureTransform, 28);
SWATCHD_SERIALISED(api::TextureRef, 40);
SWATCHD_SERIALISED(api::Warning, 96);
SWATCHD_SERIALISED(api::Material, 928);
SWATCHD_SERIALISED(api::Quality, 128);
SWATCHD_SERIALISED(api::Background, 16);
SWATCHD_SERIALISED(compute::EnvironmentImage, 64);
SWATCHD_SERIALISED(compute::TextureImage, 56);
SWATCHD_SERIALISED(compute::SwatchJob, 936);
SWATCHD_SERIALISED(compute::RenderSettings, 304);
SWATCHD_SERIALISED(compute::RenderBatch, 360);
SWATCHD_SERIALISED(compute::RenderResult, 272);  // all but queue_ms, the scheduler's (HTTP side)
SWATCHD_SERIALISED(compute::DeviceInfo, 152);
SWATCHD_SERIALISED(api::ApiError, 112);

// ---- api:: ------------------------------------------------------------------------------------

void put(Writer& w, const api::ApiError& e) {
  w.u32(std::uint32_t(e.code));
  w.str(e.detail);
  w.str(e.field);
  w.str(e.pointer);
  w.i32(e.retry_after_s);
}
void get(Reader& r, api::ApiError& e) {
  e.code = r.enumeration<api::ErrorCode>(std::uint32_t(api::ErrorCode::DeadlineExceeded));
  r.str(e.detail);
  r.str(e.field);
  r.str(e.pointer);
  r.i32(e.retry_after_s);
}

void put(Writer& w, const api::TextureRef& t) {
  w.i32(t.texture);
  w.i32(t.tex_coord);
  w.f32(t.scale);
  w.pod(t.transform.offset);
  w.f32(t.transform.rotation);
  w.pod(t.transform.scale);
  w.i32(t.transform.tex_coord);
  w.boolean(t.transform.present);
}
void get(Reader& r, api::TextureRef& t) {
  r.i32(t.texture);
  r.i32(t.tex_coord);
  r.f32(t.scale);
  r.pod(t.transform.offset);
  r.f32(t.transform.rotation);
  r.pod(t.transform.scale);
  r.i32(t.transform.tex_coord);
  r.boolean(t.transform.present);
}

void put(Writer& w, const api::Warning& x) {
  w.str(x.code);
  w.str(x.detail);
  w.str(x.pointer);
}
void get(Reader& r, api::Warning& x) {
  r.str(x.code);
  r.str(x.detail);
  r.str(x.pointer);
}

void put(Writer& w, const std::string& s) {
  w.str(s);
}
void get(Reader& r, std::string& s) {
  r.str(s);
}

// Every element codec put_list / get_list may need, declared before those templates (the
// element types live in other namespaces, so argument-dependent lookup would not find them).
void put(Writer& w, const compute::LinearImage& i);
void get(Reader& r, compute::LinearImage& i);
void put(Writer& w, const compute::DisplayImage& i);
void get(Reader& r, compute::DisplayImage& i);
void put(Writer& w, const std::vector<float>& v);
void get(Reader& r, std::vector<float>& v);
void put(Writer& w, const api::Material& m);
void get(Reader& r, api::Material& m);
void put(Writer& w, const compute::TextureImage& t);
void get(Reader& r, compute::TextureImage& t);
void put(Writer& w, const compute::SwatchJob& j);
void get(Reader& r, compute::SwatchJob& j);

// Vectors of non-trivial elements: a count (checked against the bytes left, each element taking
// at least `min_bytes`) then each element.
template <class T>
void put_list(Writer& w, const std::vector<T>& v) {
  w.u64(v.size());
  for (const T& x : v) put(w, x);
}
template <class T>
void get_list(Reader& r, std::vector<T>& v, std::size_t min_bytes) {
  const std::size_t n = r.count(min_bytes);
  v.clear();
  v.resize(n);
  for (T& x : v) get(r, x);
}

void put(Writer& w, const api::Material& m) {
  w.i32(m.index);
  w.str(m.name);
  w.pod(m.base_color);
  w.f32(m.metallic);
  w.f32(m.roughness);
  w.pod(m.emissive);
  w.f32(m.emissive_strength);
  w.f64(m.ior);
  w.f32(m.specular);
  w.pod(m.specular_color);
  w.f32(m.transmission);
  w.f32(m.thickness);
  w.f64(m.attenuation_distance);
  w.pod(m.attenuation_color);
  w.boolean(m.volume);
  w.f32(m.dispersion);
  w.f32(m.clearcoat);
  w.f32(m.clearcoat_roughness);
  w.f32(m.iridescence);
  w.f32(m.iridescence_ior);
  w.f32(m.iridescence_thickness_min);
  w.f32(m.iridescence_thickness_max);
  w.pod(m.sheen_color);
  w.f32(m.sheen_roughness);
  w.f32(m.anisotropy_strength);
  w.f32(m.anisotropy_rotation);
  for (const auto& t : m.textures) put(w, t);
  put_list(w, m.extensions);
  w.boolean(m.unlit);
  w.boolean(m.spec_gloss);
  put_list(w, m.warnings);
}
void get(Reader& r, api::Material& m) {
  r.i32(m.index);
  r.str(m.name);
  r.pod(m.base_color);
  r.f32(m.metallic);
  r.f32(m.roughness);
  r.pod(m.emissive);
  r.f32(m.emissive_strength);
  r.f64(m.ior);
  r.f32(m.specular);
  r.pod(m.specular_color);
  r.f32(m.transmission);
  r.f32(m.thickness);
  r.f64(m.attenuation_distance);
  r.pod(m.attenuation_color);
  r.boolean(m.volume);
  r.f32(m.dispersion);
  r.f32(m.clearcoat);
  r.f32(m.clearcoat_roughness);
  r.f32(m.iridescence);
  r.f32(m.iridescence_ior);
  r.f32(m.iridescence_thickness_min);
  r.f32(m.iridescence_thickness_max);
  r.pod(m.sheen_color);
  r.f32(m.sheen_roughness);
  r.f32(m.anisotropy_strength);
  r.f32(m.anisotropy_rotation);
  for (auto& t : m.textures) get(r, t);
  get_list(r, m.extensions, 8);
  r.boolean(m.unlit);
  r.boolean(m.spec_gloss);
  get_list(r, m.warnings, 24);
}

void put(Writer& w, const api::Quality& q) {
  w.str(q.preset);
  w.u32(std::uint32_t(q.integrator));
  w.u32(std::uint32_t(q.lighting));
  w.i32(q.samples);
  w.i32(q.aa);
  w.i32(q.env_width);
  w.i32(q.prefilter_samples);
  w.i32(q.specular_levels);
  w.i32(q.irradiance_width);
  w.u32(std::uint32_t(q.precision));
  w.i32(q.bounces);
  w.i32(q.transmission_samples);
  w.f64(q.target_error);
  w.i32(q.light_samples);
  w.i32(q.filtered_samples);
  w.i32(q.filtered_rays);
  w.f64(q.quadrature_tolerance);
  w.i32(q.quadrature_rays);
  w.f64(q.quadrature_min_roughness);
  w.u32(q.seed);
}
void get(Reader& r, api::Quality& q) {
  r.str(q.preset);
  q.integrator = r.enumeration<api::Integrator>(std::uint32_t(api::Integrator::MonteCarlo));
  q.lighting = r.enumeration<api::Lighting>(std::uint32_t(api::Lighting::Draft));
  r.i32(q.samples);
  r.i32(q.aa);
  r.i32(q.env_width);
  r.i32(q.prefilter_samples);
  r.i32(q.specular_levels);
  r.i32(q.irradiance_width);
  q.precision = r.enumeration<api::Precision>(std::uint32_t(api::Precision::Fp64));
  r.i32(q.bounces);
  r.i32(q.transmission_samples);
  r.f64(q.target_error);
  r.i32(q.light_samples);
  r.i32(q.filtered_samples);
  r.i32(q.filtered_rays);
  r.f64(q.quadrature_tolerance);
  r.i32(q.quadrature_rays);
  r.f64(q.quadrature_min_roughness);
  r.u32(q.seed);
}

// ---- compute:: --------------------------------------------------------------------------------

void put(Writer& w, const compute::TextureImage& t) {
  w.i32(t.width);
  w.i32(t.height);
  w.pod_vector(t.rgba);
  w.i32(t.mag_filter);
  w.i32(t.min_filter);
  w.i32(t.wrap_s);
  w.i32(t.wrap_t);
  w.boolean(t.srgb);
}
void get(Reader& r, compute::TextureImage& t) {
  r.i32(t.width);
  r.i32(t.height);
  r.pod_vector(t.rgba);
  r.i32(t.mag_filter);
  r.i32(t.min_filter);
  r.i32(t.wrap_s);
  r.i32(t.wrap_t);
  r.boolean(t.srgb);
}

void put(Writer& w, const compute::SwatchJob& j) {
  put(w, j.material);
  w.f64(j.ior);
}
void get(Reader& r, compute::SwatchJob& j) {
  get(r, j.material);
  r.f64(j.ior);
}

void put(Writer& w, const compute::RenderSettings& s) {
  w.i32(s.size);
  w.u32(std::uint32_t(s.model));
  w.u32(std::uint32_t(s.background.kind));
  w.pod(s.background.srgb);
  w.u32(std::uint32_t(s.tonemap));
  w.boolean(s.want_display);
  w.boolean(s.want_linear);
  w.str(s.environment);
  w.boolean(s.custom_environment != nullptr);
  if (s.custom_environment) {
    w.i32(s.custom_environment->width);
    w.i32(s.custom_environment->height);
    w.pod_vector(s.custom_environment->rgb);
    w.str(s.custom_environment->key);
  }
  w.boolean(s.environment_file.has_value());
  if (s.environment_file) {
    w.str(s.environment_file->path);
    w.str(s.environment_file->key);
    w.i32(s.environment_file->max_side);
  }
  w.f64(s.environment_rotation);
  put(w, s.quality);
  w.boolean(s.want_truncation);
  w.boolean(s.all_features);
}
void get(Reader& r, compute::RenderSettings& s) {
  r.i32(s.size);
  s.model = r.enumeration<api::Model>(std::uint32_t(api::Model::Gltf));
  s.background.kind =
      r.enumeration<api::Background::Kind>(std::uint32_t(api::Background::Kind::Pattern));
  r.pod(s.background.srgb);
  s.tonemap = r.enumeration<api::Tonemap>(std::uint32_t(api::Tonemap::None));
  r.boolean(s.want_display);
  r.boolean(s.want_linear);
  r.str(s.environment);
  bool custom = false;
  r.boolean(custom);
  if (custom) {
    auto env = std::make_shared<compute::EnvironmentImage>();
    r.i32(env->width);
    r.i32(env->height);
    r.pod_vector(env->rgb);
    r.str(env->key);
    s.custom_environment = std::move(env);
  } else {
    s.custom_environment.reset();
  }
  bool file = false;
  r.boolean(file);
  if (file) {
    compute::EnvironmentFile f;
    r.str(f.path);
    r.str(f.key);
    r.i32(f.max_side);
    s.environment_file = std::move(f);
  } else {
    s.environment_file.reset();
  }
  r.f64(s.environment_rotation);
  get(r, s.quality);
  r.boolean(s.want_truncation);
  r.boolean(s.all_features);
}

void put(Writer& w, const compute::LinearImage& i) {
  w.i32(i.width);
  w.i32(i.height);
  w.pod_vector(i.rgba);
}
void get(Reader& r, compute::LinearImage& i) {
  r.i32(i.width);
  r.i32(i.height);
  r.pod_vector(i.rgba);
}
void put(Writer& w, const compute::DisplayImage& i) {
  w.i32(i.width);
  w.i32(i.height);
  w.pod_vector(i.rgba);
}
void get(Reader& r, compute::DisplayImage& i) {
  r.i32(i.width);
  r.i32(i.height);
  r.pod_vector(i.rgba);
}
void put(Writer& w, const std::vector<float>& v) {
  w.pod_vector(v);
}
void get(Reader& r, std::vector<float>& v) {
  r.pod_vector(v);
}

void put(Writer& w, const compute::RenderResult& x) {
  put_list(w, x.linear);
  put_list(w, x.display);
  w.f64(x.render_ms);
  w.f64(x.tonemap_ms);
  w.f64(x.prepare_ms);
  w.i32(x.dispatches);
  w.i32(x.samples);
  put_list(w, x.variants);
  put_list(w, x.job_variants);
  w.i32(x.variants_compiled);
  w.f64(x.compile_ms);
  w.i32(x.environment_hits);
  w.i32(x.environment_misses);
  w.pod_vector(x.truncation_max);
  put_list(w, x.truncation);
  w.f64(x.std_error_rms);
  w.f64(x.std_error_max);
  w.pod_vector(x.job_samples);
  w.pod_vector(x.job_std_error);
}
void get(Reader& r, compute::RenderResult& x) {
  get_list(r, x.linear, 16);
  get_list(r, x.display, 16);
  r.f64(x.render_ms);
  r.f64(x.tonemap_ms);
  r.f64(x.prepare_ms);
  r.i32(x.dispatches);
  r.i32(x.samples);
  get_list(r, x.variants, 8);
  get_list(r, x.job_variants, 8);
  r.i32(x.variants_compiled);
  r.f64(x.compile_ms);
  r.i32(x.environment_hits);
  r.i32(x.environment_misses);
  r.pod_vector(x.truncation_max);
  get_list(r, x.truncation, 8);
  r.f64(x.std_error_rms);
  r.f64(x.std_error_max);
  r.pod_vector(x.job_samples);
  r.pod_vector(x.job_std_error);
}

void put(Writer& w, const compute::DeviceInfo& d) {
  w.str(d.device_name);
  w.str(d.driver_name);
  w.str(d.driver_info);
  w.str(d.api_version);
  w.u32(d.max_workgroup_count_z);
  w.u64(d.max_storage_buffer_range);
  w.boolean(d.shader_float64);
}
void get(Reader& r, compute::DeviceInfo& d) {
  r.str(d.device_name);
  r.str(d.driver_name);
  r.str(d.driver_info);
  r.str(d.api_version);
  r.u32(d.max_workgroup_count_z);
  r.u64(d.max_storage_buffer_range);
  r.boolean(d.shader_float64);
}

// Decodes a whole payload with `body`, which must consume it exactly.
template <class T, class Body>
api::Expected<T> decode_payload(std::string_view payload, const char* what, Body body) {
  Reader r(payload);
  T out;
  body(r, out);
  if (r.failed() || !r.at_end())
    return api::make_error(api::ErrorCode::Internal,
                           std::string("worker protocol: a ") + what + " message is " +
                               (r.failed() ? r.failure() : "followed by stray bytes"));
  return out;
}

}  // namespace

api::Expected<FrameHeader> decode_header(std::string_view bytes, std::uint64_t max_payload) {
  auto bad = [](const std::string& why) {
    return api::make_error(api::ErrorCode::Internal, "worker protocol: " + why);
  };
  if (bytes.size() < kHeaderBytes) return bad("a frame header needs 16 bytes");
  Reader r(bytes.substr(0, kHeaderBytes));
  std::uint32_t magic = 0;
  std::uint16_t version = 0, type = 0;
  FrameHeader h;
  r.u32(magic);
  r.u16(version);
  r.u16(type);
  r.u64(h.length);
  if (magic != kMagic) return bad("not a frame (bad magic)");
  if (version != kVersion)
    return bad("version " + std::to_string(version) + ", this end speaks " +
               std::to_string(kVersion));
  if (type < std::uint16_t(MessageType::Hello) || type > std::uint16_t(MessageType::Reply))
    return bad("unknown message type " + std::to_string(type));
  if (h.length > max_payload)
    return bad("a frame of " + std::to_string(h.length) + " bytes is over the limit of " +
               std::to_string(max_payload));
  h.type = MessageType(type);
  return h;
}

std::string frame_header(MessageType type, std::uint64_t payload_bytes) {
  Writer w;
  w.u32(kMagic);
  w.u16(kVersion);
  w.u16(std::uint16_t(type));
  w.u64(payload_bytes);
  return w.take();
}

std::string encode_frame(MessageType type, std::string_view payload) {
  return frame_header(type, payload.size()).append(payload);
}

std::string encode(const Hello& m) {
  Writer w;
  w.boolean(m.ok);
  w.i32(m.pid);
  put(w, m.device);
  put_list(w, m.environments);
  put(w, m.error);
  return w.take();
}

std::string encode_render(std::uint64_t id, const compute::RenderBatch& batch,
                          std::chrono::steady_clock::time_point deadline) {
  Writer w;
  w.u64(id);
  put_list(w, batch.jobs);
  put(w, batch.settings);
  put_list(w, batch.textures);
  // steady_clock is CLOCK_MONOTONIC: one clock for the pool and its workers on this machine.
  w.u64(static_cast<std::uint64_t>(deadline.time_since_epoch().count()));
  return w.take();
}

std::string encode(const RenderRequest& m) {
  return encode_render(m.id, m.batch, m.batch.deadline);
}

std::string encode(const Reply& m) {
  // The images are almost all of a reply: room for them at once, so that the payload is not
  // copied (and its pages faulted in) again at each doubling of the string.
  std::size_t bytes = 4096 + m.result.truncation_max.size() * 4;
  for (const auto& i : m.result.display) bytes += i.rgba.size() + 16;
  for (const auto& i : m.result.linear) bytes += i.rgba.size() * sizeof(float) + 16;
  for (const auto& t : m.result.truncation) bytes += t.size() * sizeof(float) + 8;
  Writer w;
  w.reserve(bytes);
  w.u64(m.id);
  w.boolean(m.ok);
  if (m.ok)
    put(w, m.result);
  else
    put(w, m.error);
  return w.take();
}

api::Expected<Hello> decode_hello(std::string_view payload) {
  return decode_payload<Hello>(payload, "hello", [](Reader& r, Hello& m) {
    r.boolean(m.ok);
    r.i32(m.pid);
    get(r, m.device);
    get_list(r, m.environments, 8);
    get(r, m.error);
  });
}

api::Expected<RenderRequest> decode_render_request(std::string_view payload) {
  return decode_payload<RenderRequest>(payload, "render", [](Reader& r, RenderRequest& m) {
    r.u64(m.id);
    get_list(r, m.batch.jobs, 100);
    get(r, m.batch.settings);
    get_list(r, m.batch.textures, 32);
    std::uint64_t deadline = 0;
    r.u64(deadline);
    m.batch.deadline = std::chrono::steady_clock::time_point(
        std::chrono::steady_clock::duration(static_cast<std::int64_t>(deadline)));
  });
}

api::Expected<Reply> decode_reply(std::string_view payload) {
  return decode_payload<Reply>(payload, "reply", [](Reader& r, Reply& m) {
    r.u64(m.id);
    r.boolean(m.ok);
    if (m.ok)
      get(r, m.result);
    else
      get(r, m.error);
  });
}

}  // namespace swatchd::server::wire
