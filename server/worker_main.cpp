#include "server/worker_main.hpp"

#include <sys/prctl.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <limits>
#include <new>
#include <string>
#include <thread>

#include "compute/fault_injection.hpp"
#include "compute/shader_compiler.hpp"
#include "server/heap_policy.hpp"
#include "server/worker_channel.hpp"
#include "server/worker_protocol.hpp"

namespace swatchd::server {
namespace {

// Requests are bounded by the pool's limits; this only keeps a broken stream from growing a
// buffer without end.
constexpr std::uint64_t kMaxRequestBytes = std::uint64_t(4) << 30;

bool send(int fd, wire::MessageType type, const std::string& payload) {
  // The header, then the payload: a reply's images are not copied into one frame string.
  return send_frame(fd, wire::frame_header(type, payload.size()), Clock::time_point::max()).ok() &&
         send_frame(fd, payload, Clock::time_point::max()).ok();
}

wire::Reply render_one(compute::Renderer& renderer, const wire::RenderRequest& request) {
  wire::Reply reply;
  reply.id = request.id;
  if (compute::fault_active(compute::Fault::Slow))  // tests: SWATCHD_FAULT=slow
    std::this_thread::sleep_for(std::chrono::milliseconds(compute::kSlowRenderMs));
  try {
    auto result = renderer.render(request.batch);
    reply.ok = result.ok();
    if (result)
      reply.result = std::move(*result);
    else
      reply.error = result.error();
  } catch (const std::bad_alloc&) {
    reply.error = api::make_error(api::ErrorCode::WorkerMemoryLimit,
                                  "the render worker ran out of memory for this batch");
  } catch (const std::exception& e) {
    reply.error = api::make_error(api::ErrorCode::RenderFailed,
                                  std::string("the renderer threw: ") + e.what());
  }
  return reply;
}

}  // namespace

api::Status render_first_variant(compute::Renderer& renderer) {
  compute::RenderBatch batch;
  batch.jobs.push_back({});
  batch.settings.size = kFirstVariantSize;
  batch.settings.want_linear = false;
  auto result = renderer.render(batch);
  if (!result) return result.error();
  return api::ok_status();
}

int run_worker(compute::Renderer& renderer, int fd) {
  // A reply's images reuse freed heap (heap_policy.hpp). The renderer's threads already have
  // their arenas, so their number stays glibc's.
  keep_freed_heap(std::size_t(64) << 20, 0);
  // Before the worker says it is ready: the first request's variant, and glslang's tables (a
  // seeded start has not needed glslang yet), so that a first request does not share the
  // device's queue and the cores with them. Not with alloc or shader faults injected: the tests
  // that inject them count on their requests meeting them.
  if (!compute::fault_active(compute::Fault::Alloc) &&
      !compute::fault_active(compute::Fault::Shader)) {
    (void)render_first_variant(renderer);
    (void)compute::warm_shader_compiler();
  }
  compute::arm_render_faults();
  wire::Hello hello;
  hello.ok = true;
  hello.pid = int(::getpid());
  hello.device = renderer.device_info();
  hello.environments = renderer.builtin_environments();
  if (!send(fd, wire::MessageType::Hello, wire::encode(hello))) return 0;
  for (;;) {
    ReceivedFrame frame;
    const IoOutcome in = receive_frame(fd, kMaxRequestBytes, Clock::time_point::max(), frame);
    if (in.status == IoStatus::Closed) return 0;
    if (!in.ok() || frame.header.type != wire::MessageType::Render) {
      std::fprintf(stderr, "swatchd worker: bad frame from the pool: %s\n", in.detail.c_str());
      return 3;
    }
    wire::Reply reply;
    if (auto request = wire::decode_render_request(frame.payload)) {
      frame.payload = std::string();  // the batch holds what it needs
      reply = render_one(renderer, *request);
    } else {
      reply.error = request.error();
    }
    if (!send(fd, wire::MessageType::Reply, wire::encode(reply))) return 0;
  }
}

int report_worker_failure(const api::ApiError& error, int fd) {
  wire::Hello hello;
  hello.ok = false;
  hello.pid = int(::getpid());
  hello.error = error;
  send(fd, wire::MessageType::Hello, wire::encode(hello));
  return 3;
}

int worker_main(int argc, char** argv, const RendererFactory& factory) {
  int fd = -1;
  for (int i = 2; i + 1 < argc; ++i)
    if (std::string(argv[i]) == "--fd") fd = std::atoi(argv[i + 1]);
  if (fd < 3) {
    std::fprintf(stderr, "usage: %s worker --fd N (started by swatchd serve, not by hand)\n",
                 argc > 0 ? argv[0] : "swatchd");
    return 2;
  }
  // Die with the pool; take no descriptor of the HTTP process (listening socket, clients) along.
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  ::close_range(3, unsigned(fd) - 1, 0);
  ::close_range(unsigned(fd) + 1, std::numeric_limits<unsigned>::max(), 0);
  std::signal(SIGPIPE, SIG_IGN);
  auto renderer = factory();
  if (!renderer) return report_worker_failure(renderer.error(), fd);
  return run_worker(**renderer, fd);
}

}  // namespace swatchd::server
