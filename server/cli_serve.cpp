#include "server/cli_serve.hpp"

#include <pthread.h>

#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <thread>

namespace swatchd::cli {
namespace {

void reload_tokens(server::Auth* auth) {
  if (auth == nullptr) return;
  auto n = auth->reload();
  if (n)
    std::fprintf(stderr, "swatchd: SIGHUP, %zu auth tokens in force\n", *n);
  else
    std::fprintf(stderr, "swatchd: SIGHUP, tokens kept: %s\n", n.error().detail.c_str());
}

}  // namespace

int run_serve(const ServeConfig& config) {
  // SIGINT/SIGTERM are taken by a thread with sigwait: a graceful stop, not async-signal code.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGHUP);  // re-reads the auth tokens file
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  auto renderer = compute::create_vulkan_renderer(config.renderer);
  if (!renderer) {
    print_error(std::cerr, renderer.error());
    return 1;
  }
  const auto info = (*renderer)->device_info();
  server::SwatchService service(**renderer, config.service);
  std::unique_ptr<server::Auth> auth;
  if (!config.auth.tokens_file.empty()) {
    auto a = server::Auth::create(config.auth);
    if (!a) {
      print_error(std::cerr, a.error());
      return 1;
    }
    auth = std::move(*a);
  }
  server::HttpConfig http_config = config.http;
  http_config.auth = auth.get();
  server::HttpServer server(service, http_config);
  const server::HttpConfig& http = config.http;
  if (!server.bind_to_port(http.host, http.port)) {
    std::cerr << "swatchd: cannot listen on " << http.host << ":" << http.port << "\n";
    return 1;
  }
  std::thread waiter([&] {
    int sig = 0;
    while (sigwait(&signals, &sig) == 0 && sig == SIGHUP) reload_tokens(auth.get());
    std::fprintf(stderr, "swatchd: signal %d, stopping\n", sig);
    server.stop();
  });
  std::fprintf(stderr, "swatchd: listening on http://%s:%d (device: %s)\n", http.host.c_str(),
               server.port(), info.device_name.c_str());
  const bool ok = server.listen_after_bind();
  pthread_kill(waiter.native_handle(), SIGTERM);  // wakes the waiter if listen ended by itself
  waiter.join();
  return ok ? 0 : 1;
}

}  // namespace swatchd::cli
