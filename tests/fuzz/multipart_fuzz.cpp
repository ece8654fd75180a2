// Fuzz target multipart: a multipart/form-data body as POST /v1/swatches receives it. httplib's
// own multipart parser (the Debian 0.11.4 library, threat T12 in docs/threats.md) splits the body
// and feeds server::MultipartCollector, which counts and sizes the parts; a finished upload then
// goes through api::load_gltf. The request line and headers are fixed (boundary kBoundary,
// Content-Length = the input's size); the input is the body.
#include <httplib.h>

#include <cstring>
#include <string>

#include "api/gltf_upload.hpp"
#include "server/multipart.hpp"
#include "tests/fuzz/fuzz_target.hpp"

namespace {

constexpr const char* kBoundary = "swatchd-fuzz-boundary";

// The request as a byte stream; the response is written nowhere.
class MemoryStream final : public httplib::Stream {
 public:
  explicit MemoryStream(std::string bytes) : bytes_(std::move(bytes)) {}
  bool is_readable() const override { return true; }
  bool is_writable() const override { return true; }
  ssize_t read(char* ptr, std::size_t size) override {
    const std::size_t n = std::min(size, bytes_.size() - pos_);
    std::memcpy(ptr, bytes_.data() + pos_, n);
    pos_ += n;
    return static_cast<ssize_t>(n);
  }
  ssize_t write(const char*, std::size_t size) override { return static_cast<ssize_t>(size); }
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1", port = 1;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1", port = 2;
  }
  socket_t socket() const override { return -1; }

 private:
  std::string bytes_;
  std::size_t pos_ = 0;
};

// process_request is protected in httplib 0.11.4: this subclass only makes it callable.
class FuzzServer final : public httplib::Server {
 public:
  FuzzServer() {
    Post("/v1/swatches",
         [this](const httplib::Request& req, httplib::Response& res,
                const httplib::ContentReader& reader) { handle(req, res, reader); });
  }
  void serve(std::string request) {
    MemoryStream stream(std::move(request));
    bool closed = false;
    process_request(stream, true, closed, nullptr);
  }

 private:
  void handle(const httplib::Request& req, httplib::Response& res,
              const httplib::ContentReader& reader) {
    using namespace swatchd;
    auto boundary = server::multipart_boundary(req.get_header_value("Content-Type"));
    if (!boundary || !req.is_multipart_form_data()) return;
    server::MultipartCollector parts(limits_);
    const bool ok = reader(
        [&](const httplib::MultipartFormData& part) {
          return parts.on_part(part.name, part.filename);
        },
        [&](const char* data, std::size_t size) { return parts.on_data(data, size); });
    if (parts.error()) fuzz::expect_not_internal(*parts.error(), "MultipartCollector");
    res.status = ok ? 200 : 400;
    if (!ok) return;
    auto upload = parts.finish();
    if (!upload) fuzz::expect_not_internal(upload.error(), "MultipartCollector::finish");
    if (!upload) return;
    auto asset = api::load_gltf(upload->upload, limits_);
    if (!asset) fuzz::expect_not_internal(asset.error(), "load_gltf");
  }
  swatchd::api::Limits limits_;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static FuzzServer server;
  std::string request = "POST /v1/swatches HTTP/1.1\r\nHost: fuzz\r\n";
  request += "Content-Type: multipart/form-data; boundary=" + std::string(kBoundary) + "\r\n";
  request += "Content-Length: " + std::to_string(size) + "\r\n\r\n";
  request += swatchd::fuzz::bytes(data, size);
  server.serve(std::move(request));
  return 0;
}
