// A real HttpServer + SwatchService on 127.0.0.1 (ephemeral port), served by a thread, stopped
// and joined by the destructor, over whatever renderer the test brings (fake or real).
#pragma once

#include <httplib.h>

#include <memory>
#include <stdexcept>
#include <thread>
#include <utility>

#include "compute/renderer.hpp"
#include "server/http_server.hpp"
#include "server/swatch_service.hpp"

namespace swatchd::testkit {

class LoopbackServer {
 public:
  LoopbackServer(compute::Renderer& renderer, server::HttpConfig http,
                 server::ServiceConfig service)
      : service_(renderer, std::move(service)), server_(service_, std::move(http)) {
    if (!server_.bind_to_port("127.0.0.1", 0)) throw std::runtime_error("bind failed");
    thread_ = std::thread([this] { server_.listen_after_bind(); });
    if (!server_.wait_until_ready()) {
      server_.stop();
      thread_.join();
      throw std::runtime_error("server did not start");
    }
  }
  ~LoopbackServer() {
    server_.stop();
    if (thread_.joinable()) thread_.join();
  }
  LoopbackServer(const LoopbackServer&) = delete;
  LoopbackServer& operator=(const LoopbackServer&) = delete;

  int port() const { return server_.port(); }
  server::HttpServer& http() { return server_; }
  server::SwatchService& service() { return service_; }

  // write_timeout_s 0 keeps httplib's default.
  std::unique_ptr<httplib::Client> client(int read_timeout_s, int write_timeout_s = 0) const {
    auto c = std::make_unique<httplib::Client>("127.0.0.1", port());
    c->set_read_timeout(read_timeout_s, 0);
    if (write_timeout_s > 0) c->set_write_timeout(write_timeout_s, 0);
    c->set_connection_timeout(5, 0);
    return c;
  }

 private:
  server::SwatchService service_;
  server::HttpServer server_;
  std::thread thread_;
};

}  // namespace swatchd::testkit
