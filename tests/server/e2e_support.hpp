// Shared helpers of the end-to-end HTTP tests (e2e_test.cpp, bad_input_test.cpp): the REAL
// HttpServer + SwatchService on a loopback ephemeral port, backed by the REAL Vulkan renderer
// (created once per test binary: tests/compute/render_fixture.hpp's shared_renderer()), a real
// httplib::Client, and small decoders for what comes back (problem+json, base64, PNG/EXR).
#pragma once

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <httplib.h>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "api/base64.hpp"
#include "server/http_server.hpp"
#include "server/image_io.hpp"
#include "server/swatch_service.hpp"
#include "tests/compute/render_fixture.hpp"
#include "tests/server/loopback_server.hpp"

namespace swatchd::e2e {

using nlohmann::json;

// The real renderer, one per test binary (a Vulkan device costs ~1.5 s to create).
inline compute::Renderer& real_renderer() {
  return test::shared_renderer();
}

// The real server over the real renderer. Cheap: the renderer is shared, only the service,
// the listener and its pool are new.
class RealServer : public testkit::LoopbackServer {
 public:
  explicit RealServer(server::HttpConfig http = {}, server::ServiceConfig service = {})
      : LoopbackServer(real_renderer(), std::move(http), std::move(service)) {}
  std::unique_ptr<httplib::Client> client(int read_timeout_s = 120) const {
    return LoopbackServer::client(read_timeout_s, 30);
  }
};

// "a, b,c" -> {"a", "b", "c"}; "" -> {}.
inline std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  auto flush = [&] {
    const auto b = cur.find_first_not_of(" \t");
    const auto e = cur.find_last_not_of(" \t");
    if (b != std::string::npos) out.push_back(cur.substr(b, e - b + 1));
    cur.clear();
  };
  for (char c : s) {
    if (c == ',')
      flush();
    else
      cur += c;
  }
  flush();
  return out;
}

inline bool contains(const std::vector<std::string>& list, const std::string& v) {
  for (const auto& x : list)
    if (x == v) return true;
  return false;
}

inline std::string base64_decode(const std::string& in) {
  return api::base64_decode(in).value_or(std::string());
}

// PNG / EXR bytes decoded by OIIO from memory, the IOProxy attached to the reader (what
// server::decode_image means to do; see decode()). Same output: RGBA float, PNG alpha straight.
inline std::optional<server::DecodedImage> decode_with_oiio(const std::string& bytes) {
  const char* name = bytes.rfind("\x89PNG", 0) == 0            ? "image.png"
                     : bytes.rfind("\x76\x2f\x31\x01", 0) == 0 ? "image.exr"
                                                               : nullptr;
  if (!name) return std::nullopt;
  OIIO::Filesystem::IOMemReader proxy(bytes.data(), bytes.size());
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::create(name, false, &config, &proxy);
  if (!in || !in->set_ioproxy(&proxy)) return std::nullopt;
  OIIO::ImageSpec spec;
  if (!in->open(name, spec, config)) return std::nullopt;
  server::DecodedImage out;
  out.width = spec.width, out.height = spec.height, out.channels = spec.nchannels;
  out.pixels.resize(static_cast<std::size_t>(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, out.pixels.data()))
    return std::nullopt;
  return out;
}

// The body as a decoded image, or a test failure. server::decode_image first; when it fails
// (OIIO 2.4 ignores the IOProxy handed to ImageInput::create(..., do_open=false, ...) unless
// set_ioproxy is called, so it looks for a file named "image.png": see
// E2eImageIo.DecodeImageReadsTheServersOwnPngAndExr) the bytes are decoded here instead, so that
// the HTTP tests still check what the server sent.
inline std::optional<server::DecodedImage> decode(const std::string& bytes) {
  if (auto img = server::decode_image(bytes)) return std::move(*img);
  if (auto img = decode_with_oiio(bytes)) return img;
  ADD_FAILURE() << "image does not decode (" << bytes.size() << " bytes)";
  return std::nullopt;
}

// Channel c of pixel (x, y).
inline float px(const server::DecodedImage& img, int x, int y, int c) {
  return img.pixels[(static_cast<std::size_t>(y) * img.width + x) * img.channels + c];
}

// The problem+json body of a non-2xx answer (content type checked), or a test failure.
inline json problem_of(const httplib::Result& res) {
  EXPECT_TRUE(res) << "no answer: " << httplib::to_string(res.error());
  if (!res) return {};
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/problem+json") << res->body;
  json body = json::parse(res->body, nullptr, false);
  EXPECT_FALSE(body.is_discarded()) << "problem body is not JSON: " << res->body;
  if (body.is_discarded() || !body.is_object()) return {};
  EXPECT_EQ(body.value("status", 0), res->status) << res->body;
  for (const char* member : {"type", "title", "code", "detail"})
    EXPECT_TRUE(body.contains(member) && body[member].is_string()) << member << ": " << res->body;
  return body;
}

// Server-Timing "parse;dur=1.20, render;dur=3.40" -> {name, dur}; dur < 0 when missing.
inline std::vector<std::pair<std::string, double>> server_timing_entries(const std::string& v) {
  std::vector<std::pair<std::string, double>> out;
  for (const auto& entry : split_list(v)) {
    const auto semi = entry.find(';');
    std::string name = entry.substr(0, semi);
    double dur = -1;
    const auto d = entry.find("dur=");
    if (d != std::string::npos) dur = std::strtod(entry.c_str() + d + 4, nullptr);
    out.emplace_back(name, dur);
  }
  return out;
}

}  // namespace swatchd::e2e
