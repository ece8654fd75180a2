// The worker protocol: round trips of every message, and decoding that refuses truncated,
// oversized, lying and stray bytes without reading past its input (ASan builds check that too).
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <limits>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "server/worker_channel.hpp"
#include "server/worker_protocol.hpp"

namespace {

using namespace swatchd;
using namespace std::chrono_literals;
namespace wire = swatchd::server::wire;

// A batch with a non-default value in every field the codec writes.
compute::RenderBatch full_batch() {
  compute::RenderBatch b;
  api::Material m;
  m.index = 7;
  m.name = "red \"glass\"\n";
  m.base_color = {0.1f, 0.2f, 0.3f, 0.4f};
  m.metallic = 0.25f;
  m.roughness = 0.125f;
  m.emissive = {1, 2, 3};
  m.emissive_strength = 4;
  m.ior = 1.0000001;
  m.specular = 0.5f;
  m.specular_color = {0.9f, 0.8f, 0.7f};
  m.transmission = 1;
  m.thickness = 2.5f;
  m.attenuation_distance = api::kInfiniteDistance;
  m.attenuation_color = {0.5f, 0.6f, 0.7f};
  m.volume = true;
  m.dispersion = 0.3f;
  m.clearcoat = 0.6f;
  m.clearcoat_roughness = 0.7f;
  m.iridescence = 0.8f;
  m.iridescence_ior = 1.4f;
  m.iridescence_thickness_min = 111;
  m.iridescence_thickness_max = 444;
  m.sheen_color = {0.3f, 0.2f, 0.1f};
  m.sheen_roughness = 0.9f;
  m.anisotropy_strength = 0.45f;
  m.anisotropy_rotation = -2.5f;
  m.texture(api::TextureSlot::Normal) = {2, 1, 0.5f, {{0.1f, 0.2f}, 1.5f, {2, 3}, 1, true}};
  m.extensions = {"KHR_materials_volume", "KHR_texture_transform"};
  m.unlit = true;
  m.spec_gloss = true;
  m.warnings = {{"ior_with_unlit", "detail", "/materials/0"}};
  b.jobs.push_back({m, 0.0});
  b.jobs.push_back({api::Material{}, 2.42});
  auto& s = b.settings;
  s.size = 96;
  s.model = api::Model::Gltf;
  s.background.kind = api::Background::Kind::Color;
  s.background.srgb = {0.25f, 0.5f, 0.75f};
  s.tonemap = api::Tonemap::Aces;
  s.want_display = false;
  s.want_linear = true;
  s.environment = "upload:abc";
  auto env = std::make_shared<compute::EnvironmentImage>();
  env->width = 2;
  env->height = 1;
  env->rgb = {1, 2, 3, 4, 5, std::numeric_limits<float>::infinity()};
  env->key = "upload:abc";
  s.custom_environment = env;
  s.environment_file = compute::EnvironmentFile{"/maps/hall.hdr", "dir:hall.hdr:9:7", 4096};
  s.environment_rotation = -37.25;
  s.quality.preset = "reference";
  s.quality.integrator = api::Integrator::MonteCarlo;
  s.quality.lighting = api::Lighting::Draft;
  s.quality.samples = 1024;
  s.quality.aa = 3;
  s.quality.env_width = 512;
  s.quality.prefilter_samples = 64;
  s.quality.specular_levels = 4;
  s.quality.irradiance_width = 32;
  s.quality.precision = api::Precision::Fp64;
  s.quality.bounces = 5;
  s.quality.transmission_samples = 8;
  s.quality.target_error = 0.01;
  s.quality.light_samples = 3;
  s.quality.filtered_samples = 12;
  s.quality.filtered_rays = 6;
  s.quality.quadrature_tolerance = 0.07;
  s.quality.quadrature_rays = 9;
  s.quality.quadrature_min_roughness = 0.35;
  s.quality.seed = 99;
  s.want_truncation = true;
  s.all_features = true;
  compute::TextureImage t;
  t.width = 1;
  t.height = 2;
  t.rgba = {1, 2, 3, 4, 5, 6, 7, 8};
  t.mag_filter = 9728;
  t.min_filter = 9984;
  t.wrap_s = 33071;
  t.wrap_t = 33648;
  t.srgb = true;
  b.textures.push_back(t);
  return b;
}

compute::RenderResult full_result() {
  compute::RenderResult r;
  r.linear.push_back({1, 1, {0.5f, -0.0f, 1e30f, 1}});
  r.display.push_back({1, 1, {255, 0, 128, 255}});
  r.render_ms = 1.5;
  r.tonemap_ms = 0.25;
  r.prepare_ms = 0.125;
  r.dispatches = 3;
  r.samples = 64;
  r.variants = {"", "FEATURE_CLEARCOAT"};
  r.job_variants = {"FEATURE_CLEARCOAT", ""};
  r.variants_compiled = 1;
  r.compile_ms = 512.5;
  r.environment_hits = 0;
  r.environment_misses = 1;
  r.truncation_max = {0.01f, 0};
  r.truncation = {{0.1f, 0.2f}, {}};
  r.std_error_rms = 0.003;
  r.std_error_max = 0.02;
  r.job_samples = {64, 1024};
  r.job_std_error = {0.004, 0.009};
  return r;
}

TEST(WorkerProtocol, RoundTripsEveryFieldOfARenderBatch) {
  const compute::RenderBatch in = full_batch();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(1234);
  auto out = wire::decode_render_request(wire::encode_render(42, in, deadline));
  ASSERT_TRUE(out.ok()) << out.error().detail;
  EXPECT_EQ(out->id, 42u);
  const auto& b = out->batch;
  EXPECT_EQ(b.deadline, deadline);
  ASSERT_EQ(b.jobs.size(), 2u);
  const api::Material& m = b.jobs[0].material;
  const api::Material& w = in.jobs[0].material;
  EXPECT_EQ(m.index, 7);
  EXPECT_EQ(m.name, w.name);
  EXPECT_EQ(m.base_color, w.base_color);
  EXPECT_EQ(m.metallic, w.metallic);
  EXPECT_EQ(m.roughness, w.roughness);
  EXPECT_EQ(m.emissive, w.emissive);
  EXPECT_EQ(m.emissive_strength, w.emissive_strength);
  EXPECT_EQ(m.ior, w.ior);
  EXPECT_EQ(m.specular, w.specular);
  EXPECT_EQ(m.specular_color, w.specular_color);
  EXPECT_EQ(m.transmission, w.transmission);
  EXPECT_EQ(m.thickness, w.thickness);
  EXPECT_EQ(m.attenuation_distance, w.attenuation_distance);
  EXPECT_EQ(m.attenuation_color, w.attenuation_color);
  EXPECT_TRUE(m.volume);
  EXPECT_EQ(m.dispersion, w.dispersion);
  EXPECT_EQ(m.clearcoat, w.clearcoat);
  EXPECT_EQ(m.clearcoat_roughness, w.clearcoat_roughness);
  EXPECT_EQ(m.iridescence, w.iridescence);
  EXPECT_EQ(m.iridescence_ior, w.iridescence_ior);
  EXPECT_EQ(m.iridescence_thickness_min, w.iridescence_thickness_min);
  EXPECT_EQ(m.iridescence_thickness_max, w.iridescence_thickness_max);
  EXPECT_EQ(m.sheen_color, w.sheen_color);
  EXPECT_EQ(m.sheen_roughness, w.sheen_roughness);
  EXPECT_EQ(m.anisotropy_strength, w.anisotropy_strength);
  EXPECT_EQ(m.anisotropy_rotation, w.anisotropy_rotation);
  const auto& t = m.texture(api::TextureSlot::Normal);
  EXPECT_EQ(t.texture, 2);
  EXPECT_EQ(t.tex_coord, 1);
  EXPECT_EQ(t.scale, 0.5f);
  EXPECT_EQ(t.transform.offset, (std::array<float, 2>{0.1f, 0.2f}));
  EXPECT_EQ(t.transform.rotation, 1.5f);
  EXPECT_EQ(t.transform.scale, (std::array<float, 2>{2, 3}));
  EXPECT_EQ(t.transform.tex_coord, 1);
  EXPECT_TRUE(t.transform.present);
  EXPECT_FALSE(m.texture(api::TextureSlot::BaseColor).present());
  EXPECT_EQ(m.extensions, w.extensions);
  EXPECT_TRUE(m.unlit);
  EXPECT_TRUE(m.spec_gloss);
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_EQ(m.warnings[0].pointer, "/materials/0");
  EXPECT_EQ(b.jobs[0].ior, 0.0);
  EXPECT_EQ(b.jobs[1].ior, 2.42);

  const auto& s = b.settings;
  EXPECT_EQ(s.size, 96);
  EXPECT_EQ(s.model, api::Model::Gltf);
  EXPECT_EQ(s.background.kind, api::Background::Kind::Color);
  EXPECT_EQ(s.background.srgb, in.settings.background.srgb);
  EXPECT_EQ(s.tonemap, api::Tonemap::Aces);
  EXPECT_FALSE(s.want_display);
  EXPECT_TRUE(s.want_linear);
  EXPECT_EQ(s.environment, "upload:abc");
  ASSERT_NE(s.custom_environment, nullptr);
  EXPECT_EQ(s.custom_environment->width, 2);
  EXPECT_EQ(s.custom_environment->rgb, in.settings.custom_environment->rgb);
  EXPECT_EQ(s.custom_environment->key, "upload:abc");
  ASSERT_TRUE(s.environment_file);
  EXPECT_EQ(s.environment_file->path, "/maps/hall.hdr");
  EXPECT_EQ(s.environment_file->key, "dir:hall.hdr:9:7");
  EXPECT_EQ(s.environment_file->max_side, 4096);
  EXPECT_EQ(s.environment_rotation, -37.25);
  EXPECT_EQ(s.quality.preset, "reference");
  EXPECT_EQ(s.quality.integrator, api::Integrator::MonteCarlo);
  EXPECT_EQ(s.quality.lighting, api::Lighting::Draft);
  EXPECT_EQ(s.quality.samples, 1024);
  EXPECT_EQ(s.quality.aa, 3);
  EXPECT_EQ(s.quality.env_width, 512);
  EXPECT_EQ(s.quality.prefilter_samples, 64);
  EXPECT_EQ(s.quality.specular_levels, 4);
  EXPECT_EQ(s.quality.irradiance_width, 32);
  EXPECT_EQ(s.quality.precision, api::Precision::Fp64);
  EXPECT_EQ(s.quality.bounces, 5);
  EXPECT_EQ(s.quality.transmission_samples, 8);
  EXPECT_EQ(s.quality.target_error, 0.01);
  EXPECT_EQ(s.quality.light_samples, 3);
  EXPECT_EQ(s.quality.filtered_samples, 12);
  EXPECT_EQ(s.quality.filtered_rays, 6);
  EXPECT_EQ(s.quality.quadrature_tolerance, 0.07);
  EXPECT_EQ(s.quality.quadrature_rays, 9);
  EXPECT_EQ(s.quality.quadrature_min_roughness, 0.35);
  EXPECT_EQ(s.quality.seed, 99u);
  EXPECT_TRUE(s.want_truncation);
  EXPECT_TRUE(s.all_features);
  ASSERT_EQ(b.textures.size(), 1u);
  EXPECT_EQ(b.textures[0].rgba, in.textures[0].rgba);
  EXPECT_EQ(b.textures[0].height, 2);
  EXPECT_EQ(b.textures[0].mag_filter, 9728);
  EXPECT_EQ(b.textures[0].min_filter, 9984);
  EXPECT_EQ(b.textures[0].wrap_s, 33071);
  EXPECT_EQ(b.textures[0].wrap_t, 33648);
  EXPECT_TRUE(b.textures[0].srgb);
}

TEST(WorkerProtocol, RoundTripsAResultAndAnError) {
  wire::Reply ok{5, true, full_result(), {}};
  auto out = wire::decode_reply(wire::encode(ok));
  ASSERT_TRUE(out.ok()) << out.error().detail;
  EXPECT_EQ(out->id, 5u);
  ASSERT_TRUE(out->ok);
  const auto& r = out->result;
  const auto want = full_result();
  ASSERT_EQ(r.linear.size(), 1u);
  EXPECT_EQ(std::memcmp(r.linear[0].rgba.data(), want.linear[0].rgba.data(), 16), 0);
  EXPECT_EQ(r.display[0].rgba, want.display[0].rgba);
  EXPECT_EQ(r.render_ms, 1.5);
  EXPECT_EQ(r.tonemap_ms, 0.25);
  EXPECT_EQ(r.prepare_ms, 0.125);
  EXPECT_EQ(r.dispatches, 3);
  EXPECT_EQ(r.samples, 64);
  EXPECT_EQ(r.variants, want.variants);
  EXPECT_EQ(r.job_variants, want.job_variants);
  EXPECT_EQ(r.variants_compiled, 1);
  EXPECT_EQ(r.compile_ms, 512.5);
  EXPECT_EQ(r.environment_hits, 0);
  EXPECT_EQ(r.environment_misses, 1);
  EXPECT_EQ(r.truncation_max, want.truncation_max);
  EXPECT_EQ(r.truncation, want.truncation);
  EXPECT_EQ(r.std_error_rms, 0.003);
  EXPECT_EQ(r.std_error_max, 0.02);
  EXPECT_EQ(r.job_samples, (std::vector<int>{64, 1024}));
  EXPECT_EQ(r.job_std_error, (std::vector<double>{0.004, 0.009}));

  wire::Reply bad;
  bad.id = 6;
  bad.error = api::make_error(api::ErrorCode::DeadlineExceeded, "late", "timeout_ms", "/x");
  bad.error.retry_after_s = 7;
  auto e = wire::decode_reply(wire::encode(bad));
  ASSERT_TRUE(e.ok());
  EXPECT_FALSE(e->ok);
  EXPECT_EQ(e->error.code, api::ErrorCode::DeadlineExceeded);
  EXPECT_EQ(e->error.detail, "late");
  EXPECT_EQ(e->error.field, "timeout_ms");
  EXPECT_EQ(e->error.pointer, "/x");
  EXPECT_EQ(e->error.retry_after_s, 7);
}

TEST(WorkerProtocol, RoundTripsHelloWithDeviceOrError) {
  wire::Hello h;
  h.ok = true;
  h.pid = 1234;
  h.device.device_name = "llvmpipe";
  h.device.max_storage_buffer_range = 1ull << 40;
  h.device.shader_float64 = true;
  h.environments = {"studio", "white"};
  auto out = wire::decode_hello(wire::encode(h));
  ASSERT_TRUE(out.ok());
  EXPECT_TRUE(out->ok);
  EXPECT_EQ(out->pid, 1234);
  EXPECT_EQ(out->device.device_name, "llvmpipe");
  EXPECT_EQ(out->device.max_storage_buffer_range, 1ull << 40);
  EXPECT_TRUE(out->device.shader_float64);
  EXPECT_EQ(out->environments, h.environments);
}

TEST(WorkerProtocol, NoDeadlineStaysNoDeadline) {
  const auto none = std::chrono::steady_clock::time_point::max();
  auto out = wire::decode_render_request(wire::encode_render(1, full_batch(), none));
  ASSERT_TRUE(out.ok()) << out.error().detail;
  EXPECT_EQ(out->batch.deadline, none);
}

TEST(WorkerProtocol, RefusesEveryTruncationOfAPayload) {
  const std::string bytes =
      wire::encode_render(1, full_batch(), std::chrono::steady_clock::time_point::max());
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    auto r = wire::decode_render_request(std::string_view(bytes.data(), n));
    ASSERT_FALSE(r.ok()) << "a prefix of " << n << " of " << bytes.size() << " bytes decoded";
    EXPECT_EQ(r.error().code, api::ErrorCode::Internal);
  }
  const std::string reply = wire::encode(wire::Reply{1, true, full_result(), {}});
  for (std::size_t n = 0; n < reply.size(); ++n)
    ASSERT_FALSE(wire::decode_reply(std::string_view(reply.data(), n)).ok()) << n;
}

TEST(WorkerProtocol, RefusesStrayBytesAfterAMessage) {
  auto r = wire::decode_reply(wire::encode(wire::Reply{}) + "x");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().detail.find("stray"), std::string::npos) << r.error().detail;
}

TEST(WorkerProtocol, RefusesACountLargerThanTheBytesLeftWithoutAllocating) {
  // id, then a job count of 2^62: far past the payload, and past any memory.
  std::string bytes(8, '\0');
  const std::uint64_t huge = std::uint64_t(1) << 62;
  bytes.append(reinterpret_cast<const char*>(&huge), 8);
  auto r = wire::decode_render_request(bytes);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().detail.find("count larger than the bytes"), std::string::npos)
      << r.error().detail;
}

TEST(WorkerProtocol, RefusesAnEnumOutOfRange) {
  wire::Reply bad;
  bad.error.code = api::ErrorCode::Busy;
  std::string bytes = wire::encode(bad);
  // id (8), ok (1), then the error code as u32.
  const std::uint32_t code = 9999;
  std::memcpy(bytes.data() + 9, &code, 4);
  auto r = wire::decode_reply(bytes);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().detail.find("enum"), std::string::npos) << r.error().detail;
}

TEST(WorkerProtocol, RefusesABooleanThatIsNotZeroOrOne) {
  std::string bytes = wire::encode(wire::Reply{});
  bytes[8] = 2;
  EXPECT_FALSE(wire::decode_reply(bytes).ok());
}

TEST(WorkerProtocol, HeaderChecksMagicVersionTypeAndLength) {
  const std::string frame = wire::encode_frame(wire::MessageType::Reply, "abc");
  auto h = wire::decode_header(frame, 3);
  ASSERT_TRUE(h.ok());
  EXPECT_EQ(h->type, wire::MessageType::Reply);
  EXPECT_EQ(h->length, 3u);

  auto over = wire::decode_header(frame, 2);
  ASSERT_FALSE(over.ok());
  EXPECT_NE(over.error().detail.find("over the limit of 2"), std::string::npos);
  std::string f = frame;
  f[0] = 'X';
  EXPECT_FALSE(wire::decode_header(f, 3).ok());
  f = frame;
  f[4] = char(wire::kVersion + 1);
  EXPECT_NE(wire::decode_header(f, 3).error().detail.find("version"), std::string::npos);
  f = frame;
  f[6] = 9;
  EXPECT_NE(wire::decode_header(f, 3).error().detail.find("type"), std::string::npos);
  EXPECT_FALSE(wire::decode_header(frame.substr(0, 15), 3).ok());
}

// ---- frames over a socket -------------------------------------------------------------------

struct SocketPair {
  int a = -1, b = -1;
  SocketPair() {
    int sv[2];
    EXPECT_EQ(::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv), 0);
    a = sv[0];
    b = sv[1];
  }
  ~SocketPair() {
    if (a >= 0) ::close(a);
    if (b >= 0) ::close(b);
  }
  void close_b() {
    ::close(b);
    b = -1;
  }
};

TEST(WorkerChannel, CarriesAFrameLargerThanTheSocketBuffer) {
  SocketPair sp;
  const std::string payload(5u << 20, 'p');  // 5 MiB: many socket buffers
  const std::string frame = wire::encode_frame(wire::MessageType::Render, payload);
  std::thread writer(
      [&] { EXPECT_TRUE(server::send_frame(sp.a, frame, server::Clock::now() + 10s).ok()); });
  server::ReceivedFrame got;
  const auto r = server::receive_frame(sp.b, 8u << 20, server::Clock::now() + 10s, got);
  writer.join();
  ASSERT_TRUE(r.ok()) << r.detail;
  EXPECT_EQ(got.header.type, wire::MessageType::Render);
  EXPECT_EQ(got.payload, payload);
}

TEST(WorkerChannel, APeerThatClosesMidFrameIsClosedNotAHang) {
  SocketPair sp;
  const std::string frame = wire::encode_frame(wire::MessageType::Reply, std::string(100, 'x'));
  ASSERT_EQ(::write(sp.b, frame.data(), 60), 60);
  sp.close_b();
  server::ReceivedFrame got;
  const auto r = server::receive_frame(sp.a, 1000, server::Clock::now() + 10s, got);
  EXPECT_EQ(r.status, server::IoStatus::Closed);
}

TEST(WorkerChannel, AnOversizedHeaderIsBrokenBeforeAnyPayloadIsRead) {
  SocketPair sp;
  const std::string frame = wire::encode_frame(wire::MessageType::Reply, std::string(100, 'x'));
  ASSERT_EQ(::write(sp.b, frame.data(), wire::kHeaderBytes), ssize_t(wire::kHeaderBytes));
  server::ReceivedFrame got;
  const auto r = server::receive_frame(sp.a, 99, server::Clock::now() + 10s, got);
  EXPECT_EQ(r.status, server::IoStatus::Broken);
  EXPECT_NE(r.detail.find("over the limit"), std::string::npos) << r.detail;
  EXPECT_TRUE(got.payload.empty());
}

TEST(WorkerChannel, ASilentPeerTimesOutAtTheDeadline) {
  SocketPair sp;
  server::ReceivedFrame got;
  const auto t0 = server::Clock::now();
  const auto r = server::receive_frame(sp.a, 1000, t0 + 150ms, got);
  const auto waited = server::Clock::now() - t0;
  EXPECT_EQ(r.status, server::IoStatus::Timeout);
  EXPECT_GE(waited, 150ms);
  EXPECT_LT(waited, 1s);
}

TEST(WorkerChannel, TheTickCanAbortAWait) {
  SocketPair sp;
  server::ReceivedFrame got;
  int ticks = 0;
  const auto r = server::receive_frame(sp.a, 1000, server::Clock::now() + 10s, got,
                                       [&] { return ++ticks < 3; });
  EXPECT_EQ(r.status, server::IoStatus::Aborted);
  EXPECT_EQ(ticks, 3);
}

}  // namespace
