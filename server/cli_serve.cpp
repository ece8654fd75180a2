#include "server/cli_serve.hpp"

#include <pthread.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "server/heap_policy.hpp"
#include "server/oiio_codecs.hpp"
#include "server/redis_job_store.hpp"
#include "server/render_stack.hpp"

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
  // Blocked before any thread starts, so every thread (and no handler) inherits the mask.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGHUP);  // re-reads the auth tokens file
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  // Replies, sheets and PNGs reuse freed heap (heap_policy.hpp): two arenas for the HTTP,
  // scheduler and job threads, so at most 2 x 64 MiB kept free.
  server::keep_freed_heap(std::size_t(64) << 20, 2);

  // Renders run in worker processes behind the scheduler: this process creates no Vulkan device.
  server::RenderStackConfig stack_config = config.stack;
  stack_config.max_queued = config.http.max_queued;
  server::RenderStack stack(stack_config);
  const server::WorkerSizing sizing = stack.sizing();
  server::SwatchService service(stack.renderer(), config.service);
  server::StackRunner runner(service, stack);
  std::unique_ptr<server::Auth> auth;
  if (!config.auth.tokens_file.empty()) {
    auto a = server::Auth::create(config.auth);
    if (!a) {
      print_error(std::cerr, a.error());
      return 1;
    }
    auth = std::move(*a);
  }
  if (!config.http.redis_url.empty()) {
    auto address = server::parse_redis_url(config.http.redis_url);
    const auto down = address ? server::RedisJobStore::check(*address)
                              : std::optional<std::string>(address.error().detail);
    if (down) {
      std::cerr << "swatchd: the job store: " << *down << "\n";
      return 1;
    }
  }
  server::HttpConfig http = config.http;
  http.auth = auth.get();
  // HTTP threads: the requests that may wait in the scheduler or render, plus a few for probes.
  http.max_concurrent_renders = std::max(http.max_concurrent_renders, sizing.workers);
  server::HttpServer server(service, http, runner);
  if (!server.bind_to_port(http.host, http.port)) {
    std::cerr << "swatchd: cannot listen on " << http.host << ":" << http.port << "\n";
    return 1;
  }
  std::atomic<bool> woken{false};
  std::thread waiter([&] {
    int sig = 0;
    while (sigwait(&signals, &sig) == 0 && sig == SIGHUP && !woken) reload_tokens(auth.get());
    if (woken) return;
    std::fprintf(stderr, "swatchd: signal %d, draining (grace %lld ms)\n", sig,
                 static_cast<long long>(config.drain_grace.count()));
    if (!server.drain_and_stop(config.drain_grace)) {
      std::fprintf(stderr, "swatchd: drain grace over; cutting the renders still in flight\n");
      stack.cut(
          "the service stopped before this render finished (drain grace --drain-grace-ms / "
          "SWATCHD_DRAIN_GRACE_MS = " +
          std::to_string(config.drain_grace.count()) + " ms); retry on another instance");
    }
  });
  const char* preset = std::getenv("LP_NUM_THREADS");  // then the workers inherit it
  const std::string threads = preset ? preset : std::to_string(sizing.threads_per_worker);
  const std::string memory = sizing.memory_mb ? std::to_string(sizing.memory_mb) + " MiB" : "any";
  std::fprintf(stderr,
               "swatchd: listening on http://%s:%d (%d render workers, LP_NUM_THREADS=%s, "
               "each up to %s resident, each starting)\n",
               http.host.c_str(), server.port(), sizing.workers, threads.c_str(), memory.c_str());
  // OpenImageIO's module (textures, uploaded maps, EXR and JPEG out), loaded once a worker is up.
  std::thread codecs = server::preload_oiio_codecs([&runner] { return runner.ready(); }, woken);
  const bool ok = server.listen_after_bind();  // returns once every request in flight is answered
  codecs.join();
  woken = true;
  pthread_kill(waiter.native_handle(), SIGTERM);  // wakes the waiter if listen ended by itself
  waiter.join();
  std::fprintf(stderr, "swatchd: stopped\n");
  return ok ? 0 : 1;
}

}  // namespace swatchd::cli
